"""How any model or engine is run: by name (``registry``), in this process (``harness``), and
many at a time in child processes with their timeouts, failures and progress (``runner``, the
one child-process runner of every command; ``child`` is its fresh-interpreter entry point).
``progress`` prints the runner's events, ``provenance`` records versions, machine and source,
``contract`` holds the checks every model and engine must pass.

May import: `analytic`, `engines`, `comparisons.units`; nothing else of `comparisons`.
"""
