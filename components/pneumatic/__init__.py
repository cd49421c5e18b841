"""pneumatic components."""
