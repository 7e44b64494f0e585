"""hsgm.planning."""
