"""hsgm.control."""
