"""The C templates of the exporters (``export/templates/*.c``, ``*.h``) and how they
are filled.

A template is C text with three kinds of fill-in, nothing else:

* identifiers spelled with a template prefix: ``tpl_sys_`` (the names of one fuzzy
  system, becomes ``{prefix}_{system}_``), ``tpl_`` (``{prefix}_``) and ``TPL_``
  (``{PREFIX}_``), so that a template is C a compiler reads as it stands;
* a line holding only the comment ``/*@ name @*/``: replaced by the block ``name``
  (whole lines of C, often a section of another template; possibly none);
* ``${name}`` (:class:`string.Template`): a generated value (a table, a number, a
  name in a comment), put in last, as it is.  Static templates have these only in
  comments.

A file may open with lines starting ``//``: a note to the reader, dropped on loading.
A file of sections holds named alternatives, each from a line ``/*@ section NAME @*/``
to the next such line or ``/*@ end @*/``; the C around them is there for the compiler
that checks the file alone (``tests/export/test_c_templates.py``).
"""

from __future__ import annotations

import functools
import itertools
import re
import string
from collections.abc import Mapping
from importlib import resources

__all__ = ["fill", "paste", "sections", "template", "template_names"]

_BLOCK = re.compile(r"^/\*@ (?!end @)(\w+) @\*/\n", re.MULTILINE)
_SECTION = re.compile(r"^/\*@ (?:section (\w+)|end) @\*/\n", re.MULTILINE)
_IDENT = re.compile(r"\b(tpl_sys_|tpl_|TPL_)")


def _folder() -> resources.abc.Traversable:
    return resources.files("fuzzycoupling.export").joinpath("templates")


def template_names() -> list[str]:
    """The template files shipped (``*.c``, ``*.h``), sorted."""
    return sorted(p.name for p in _folder().iterdir() if p.name.endswith((".c", ".h")))


@functools.cache
def template(name: str) -> str:
    """The text of template ``name`` (``"fis_common.c"``), its leading ``//`` note
    dropped."""
    lines = _folder().joinpath(name).read_text(encoding="utf-8").splitlines(keepends=True)
    start = 0
    while start < len(lines) and lines[start].startswith("//"):
        start += 1
    return "".join(lines[start:])


@functools.cache
def sections(name: str) -> Mapping[str, str]:
    """The sections of template ``name``, by name: whole lines of template text."""
    text = template(name)
    marks = list(_SECTION.finditer(text))
    out: dict[str, str] = {}
    for m, nxt in itertools.pairwise(marks):
        if m.group(1):
            out[m.group(1)] = text[m.end():nxt.start()]
    return out


def paste(text: str, blocks: Mapping[str, str]) -> str:
    """``text`` with each block line ``/*@ name @*/`` replaced by ``blocks[name]``.

    Every marker must be given a block of whole lines, and every block given must
    have its marker (``ValueError`` otherwise: a template and its caller disagree)."""
    found = {m.group(1) for m in _BLOCK.finditer(text)}
    if found != set(blocks) or any(b and not b.endswith("\n") for b in blocks.values()):
        raise ValueError(f"template blocks {sorted(found)}: given {sorted(blocks)} "
                         "(each whole lines)")
    return _BLOCK.sub(lambda m: blocks[m.group(1)], text)


def fill(text: str, prefix: str, *, system: str = "sys", blocks: Mapping[str, str] | None = None,
         values: Mapping[str, str] | None = None,
         renames: Mapping[str, str] | None = None) -> str:
    """``text`` with its blocks pasted (:func:`paste`), then ``renames`` (template
    identifier to template identifier) and the prefixes applied, then its ``${}``
    values put in.

    Every value of ``text`` must be given, and every one given must be used
    (``ValueError`` otherwise)."""
    text = paste(text, blocks or {})
    for old, new in (renames or {}).items():
        text = re.sub(rf"\b{old}\b", new, text)
    names = {"tpl_sys_": f"{prefix}_{system}_", "tpl_": f"{prefix}_",
             "TPL_": f"{prefix.upper()}_"}
    text = _IDENT.sub(lambda m: names[m.group(1)], text)
    tmpl = string.Template(text)
    wanted = set(tmpl.get_identifiers())
    if wanted != set(values or {}) or not tmpl.is_valid():
        raise ValueError(f"template values {sorted(wanted)}: given {sorted(values or {})}")
    return tmpl.substitute(values or {})
