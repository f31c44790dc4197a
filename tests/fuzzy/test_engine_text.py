"""An engine prints as its file text: ``.fis``, else ``.fll`` (the formats register the
printer, so that the engine imports none of them; ``tests/test_architecture.py`` checks
the imports)."""

from __future__ import annotations

import warnings

from fuzzycoupling.fuzzy import dumps_fis, dumps_fll, loads_fll, paper_engine


def test_an_engine_prints_as_fis_text_else_fll_text() -> None:
    engine = paper_engine()
    assert str(engine) == dumps_fis(engine)
    chained = loads_fll("""Engine: chained
InputVariable: x
  range: 0.0 1.0
  term: lo Triangle 0.0 0.0 1.0
OutputVariable: y
  range: 0.0 1.0
  defuzzifier: Centroid
  term: lo Triangle 0.0 0.0 1.0
RuleBlock: rules
  rule: if x is lo then y is lo
  rule: if y is lo then y is lo
""")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert str(chained) == dumps_fll(chained)  # a .fis file cannot hold chained rules
