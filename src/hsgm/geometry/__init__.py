"""Frames, rigid transforms, camera models and back-projection (numpy only)."""
