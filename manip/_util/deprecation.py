"""Old spellings of renamed public names, kept for one release with a DeprecationWarning (private module).

The policy (README, "Conventions"): a renamed parameter keeps its position, so positional calls are
unchanged; its old keyword is still accepted for one release and warns, naming the new one. A renamed
attribute stays as a property that warns and returns the new one.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])


def warn_renamed(old: str, new: str, stacklevel: int = 2) -> None:
    """A DeprecationWarning "``old`` is deprecated; use ``new``", attributed ``stacklevel`` frames up
    from the caller (2: the caller's caller, as :func:`warnings.warn` counts)."""
    warnings.warn(
        f"{old} is deprecated; use {new} (the old spelling is removed in the next release)",
        DeprecationWarning,
        stacklevel=stacklevel + 1,
    )


def renamed_keywords(**old_to_new: str) -> Callable[[F], F]:
    """Decorator: the function also takes the old keyword ``old=value`` of each renamed parameter
    ``new``, warns, and passes it on as ``new=value``. Giving both is the usual TypeError of a repeated
    argument. The mapping is kept on the function as ``deprecated_keywords`` (the vocabulary test reads
    it: each old name must lead to a parameter of the signature).

    Example:
        >>> @renamed_keywords(T="duration")
        ... def wait(duration):
        ...     return duration
        >>> wait(duration=2.0), wait.deprecated_keywords
        (2.0, {'T': 'duration'})
    """
    old_names = frozenset(old_to_new)

    def decorate(fn: F) -> F:
        name = fn.__qualname__.removesuffix(".__init__")  # a class's constructor is named by its class

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if kwargs and not old_names.isdisjoint(kwargs):  # the common call pays one set test
                for old, new in old_to_new.items():
                    if old not in kwargs:
                        continue
                    if new in kwargs:
                        raise TypeError(f"{name}() got both {new}= and its deprecated spelling {old}=")
                    warn_renamed(f"{name}: {old}=", f"{new}=", stacklevel=2)
                    kwargs[new] = kwargs.pop(old)
            return fn(*args, **kwargs)

        wrapper.deprecated_keywords = dict(old_to_new)  # type: ignore[attr-defined]
        return wrapper  # type: ignore[return-value]

    return decorate
