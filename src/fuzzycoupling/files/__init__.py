"""Reading input files within a size cap, and writing output files atomically (the
bottom layer: it imports nothing of fuzzycoupling).  See :mod:`._files`."""

from fuzzycoupling.files._files import (
    MAX_INPUT_BYTES,
    atomic_write,
    decode_utf8,
    finite_or_none,
    fsync_path,
    json_text,
    max_input_bytes,
    open_input,
    parse_toml,
    read_bytes,
    read_text,
    read_toml,
    unreadable,
    write_json,
    write_text,
)

__all__ = ["MAX_INPUT_BYTES", "atomic_write", "decode_utf8", "finite_or_none", "fsync_path",
           "json_text", "max_input_bytes", "open_input", "parse_toml", "read_bytes",
           "read_text", "read_toml", "unreadable", "write_json", "write_text"]
