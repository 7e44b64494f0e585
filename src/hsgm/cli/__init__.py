"""hsgm.cli."""
