"""What can go wrong, sorted by whose fault it is; the CLI maps each class to its exit code.

* :class:`InputError` — the user's input is wrong (a scene value, an option, an output path):
  exit code 2, nothing written.
* :class:`PlanError` (and :class:`TransportError`) — the input is valid but
  the problem cannot be solved as posed (causality, slack rope, limits, memory): exit code 3,
  nothing written.
* A plan whose forward verification misses its tolerance is written as evidence and the CLI
  exits with code 4.
* Anything else that escapes is a bug of ffcontrol: exit code 1.
"""


class InputError(ValueError):
    """Invalid user input; the one-line message starts with the offending key or option."""


class PlanError(RuntimeError):
    """The problem cannot be solved as posed; the message says where and why."""


class SceneError(InputError):
    """A scene file or override is invalid; the message names the key."""


class TransportError(RuntimeError):
    """The transport cannot be planned as posed; the message says why (also ``ffcontrol.cascade.TransportError``)."""
