"""mechanical components."""
