"""Sutton & Barto's figures, one module per chapter (``chNN_topic.py``), each under 400 lines.

Every module has ``FIGURES``: a dict from a figure's name (what ``--only`` takes: "2.2", "dyna",
...) to a function ``f(seeds, args)`` that prints rlplay's numbers beside the book's and beside a
reference computed in the same run (the exact model, or an independent implementation here),
and ``options(parser)`` (optional) for its own flags. ``benchmarks/book_figures.py`` lists the
modules in ``MODULES``; a new chapter is a new module and one line there.
"""
