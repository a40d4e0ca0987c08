"""Races: contestants on the same seeds, side by side. ``contestants`` (who races, from text),
``runner`` (the race: worker processes and what comes back), ``worker`` (a worker's loop), ``table``
(the race table's text)."""
