"""Claims of the paper (stub; filled in by the scrutiny work)."""

CLAIMS: list[dict] = []
