"""The base of every error cableswing raises on purpose: bad input, a damaged file, a failed solve, an interrupt.

Catching :class:`CableswingError` catches them all, and nothing else: an
exception of any other type out of cableswing is a bug (the property tests
hold it to that). Each error also derives from the built-in type it is a
kind of (``ValueError`` for bad input, ``OSError`` for files), so code that
catches those keeps working.
"""


class CableswingError(Exception):
    """An error cableswing raises on purpose; the message says what, where, and what to do."""
