"""The world: the scene format and its validation (``scenes``, ``fit``), the editor's model of a
grid world being drawn (``editing``, its files in ``editing_files``), and generated mazes (``mazes``)."""
