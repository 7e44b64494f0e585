"""hsgm.viz."""
