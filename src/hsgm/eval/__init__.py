"""hsgm.eval."""
