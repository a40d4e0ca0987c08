"""Function approximation (Sutton & Barto, chapters 9, 10, 13): features for linear methods."""
