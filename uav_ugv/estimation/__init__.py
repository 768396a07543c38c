"""Filters on the broadcast states, the downward camera and its fusion."""
