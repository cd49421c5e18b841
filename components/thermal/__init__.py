"""The thermal domain (:mod:`.domain`): heat ports, for a user's or a later library's
thermal components; importing this package registers it."""
from . import domain  # noqa: F401
