"""signal components."""
