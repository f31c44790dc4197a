"""The tuning studio: a local web page to design a fuzzy virtual coupling by looking
at it (``fuzzycoupling studio``).  :mod:`.model` holds what the page computes and needs
no web framework; :mod:`.app` builds the Dash page on it (the ``studio`` extra)."""
