"""Exception types of the package."""

from __future__ import annotations

__all__ = ["DataError", "DomainError", "MissingExtraError"]


class DomainError(ValueError):
    """A formula was evaluated outside its domain (the arccos of Eq. 12, a tip in the sample)."""


class DataError(ValueError):
    """A data file cannot be used: empty, malformed, missing a channel, non-monotonic..."""


class MissingExtraError(ImportError):
    """An optional dependency is missing; the message names the extra to install."""

    def __init__(self, package: str, extra: str) -> None:
        super().__init__(
            f"{package} is required for this feature: pip install 'tapgrowth[{extra}]'"
        )
