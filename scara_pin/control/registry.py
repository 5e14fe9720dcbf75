"""The law registry: every control law found by its name, never by its class.

A *law* (:class:`Law`) is one family of controllers, one arithmetic: its controller class, the
form the batch engines run it in, and its linearisation at s = 0 for the sampled-loop
analyses. A *name* in the catalogue (:class:`Entry`) is a law with a factory that sets its
parameters: "TSM" and "GFTSM" are two names of the terminal sliding law, "ITSM" and
"ITSM-tuned" two of the implicit one. The public face:

    >>> import scara_pin as sp
    >>> from scara_pin.control import build, catalogue
    >>> "CTC" in catalogue()
    True
    >>> ctrl = build("ITSM-tuned", sp.load_scara(), dt=1e-3)

``build(name, nominal, dt=1e-3, **overrides)`` calls the name's factory on the controller's
nominal robot with the sampling period and any of the law's own keyword arguments (an
unknown name, alias or override is refused with the known ones listed), and names the
controller after the entry. The simulator, the studies (:mod:`scara_pin.study.scenarios`,
the robustness study), the sampled-loop analyses and the CLI look laws up here only, so a law
defined in a user's own module runs in all of them once it is registered::

    register("PD", my_factory, law=Law(family="PD", controller_type=MyPD))

Each built-in law registers itself where it is defined (:mod:`scara_pin.control.computed_torque`
and its siblings); the study's variant "TSM-printed", which needs the paper's printed Eq. (15),
registers in :mod:`scara_pin.study.scenarios`, so it is in the catalogue once
:mod:`scara_pin.study` is imported.

Which executor runs which law: ``simulate`` runs every registered law (any object with the
:class:`~scara_pin.control.controller.Controller` protocol); the batch engines run a law
whose :attr:`Law.batch` names one of their forms (:mod:`scara_pin.batch.control`), and
refuse the others naming the engine ``"simulate"``.

The registry is per process: a study's worker processes receive the entries of the laws they
run with their tasks and register those they lack (:func:`ensure`).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidInputError
from ..model.robot import Robot, as_robot
from .controller import CheckedCall, Controller, ReferencePoint

#: A law as a function of the state alone, ``law(q, v, reference)`` → τ (nv,) [N·m | N]: what the
#: sampled-loop analyses differentiate (:mod:`scara_pin.study.sampled_loop`).
StateLaw = Callable[[np.ndarray, np.ndarray, ReferencePoint], np.ndarray]
#: ``linearise(controller, nominal)`` → (law, how): the law whose derivative at the equilibrium
#: is the controller's linearisation, or (None, why it has none).
Linearisation = Callable[[Controller, Robot], "tuple[StateLaw | None, str]"]


@dataclass(frozen=True, kw_only=True)
class Law:
    """One control law: its controller class, its batch form and its linearisation.

    Attributes:
        family: the law's name, e.g. ``"TSM"`` (a catalogue name may be a variant of it).
        controller_type: the class of the law's controllers; the registry matches a
            controller's exact type (a subclass is another law until it is registered).
        batch: the batch engines' form of the law, a key of
            :data:`scara_pin.batch.control.BATCH_FORMS` (``"ctc"``, ``"tsm"``,
            ``"itsm"``, ``"atsm"``, ``"acceleration"``: any subclass of
            :class:`~scara_pin.control.acceleration.AccelerationLaw`, a user's own included), or
            None: the law runs in ``simulate`` only.
        linearise: :data:`Linearisation`, or None: the law declares no linearisation (the
            sampled-loop analyses then say so).
        adapts: the controller estimates parameters on line (``theta_hat``, ``references``):
            the sampled-loop analysis adds the estimate to the loop's state.
    """

    family: str
    controller_type: type
    batch: str | None = None
    linearise: Linearisation | None = None
    adapts: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.family, str) or not self.family.strip():
            raise InvalidInputError("family", self.family, "a non-empty law name")
        if not isinstance(self.controller_type, type):
            raise InvalidInputError("controller_type", self.controller_type, "the law's controller class")
        if self.batch is not None and not isinstance(self.batch, str):
            raise InvalidInputError("batch", self.batch, "None or the name of a batch form, e.g. 'tsm'")
        if self.linearise is not None and not callable(self.linearise):
            raise InvalidInputError(
                "linearise", self.linearise, "None or a callable (controller, nominal) → (law, how)"
            )


@dataclass(frozen=True, kw_only=True)
class Entry:
    """A name in the catalogue: a law and the factory that sets its parameters.

    Attributes:
        name: the catalogue name, e.g. ``"ITSM-tuned"``; the built controller's ``name``.
        law: the :class:`Law` its controllers follow.
        factory: ``factory(nominal, *, dt, **overrides)`` → a controller of ``law``'s class.
        summary: one line for listings (``scara-pin summary``, the docs).
        aliases: other spellings :func:`build` accepts (names match without regard to case).
    """

    name: str
    law: Law
    factory: Callable[..., Controller]
    summary: str = ""
    aliases: tuple[str, ...] = ()

    @property
    def options(self) -> tuple[str, ...] | None:
        """The keyword overrides the factory takes (its own, or its class's when it forwards ``**kw``)."""
        names, forwards = _keywords(self.factory)
        if forwards:
            own, more = _keywords(self.law.controller_type)
            if more:
                return None  # anything goes: the class takes **kw too
            names = names + tuple(n for n in own if n not in names)
        return tuple(n for n in names if n not in ("nominal", "robot", "dt"))


def _keywords(fn: Callable) -> tuple[tuple[str, ...], bool]:
    """(the keyword-passable parameters of ``fn``, whether it also takes ``**kwargs``)."""
    params = inspect.signature(fn).parameters.values()
    kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    return tuple(p.name for p in params if p.kind in kinds), any(p.kind is p.VAR_KEYWORD for p in params)


_ENTRIES: dict[str, Entry] = {}
_KEYS: dict[str, str] = {}  # a lower-case name or alias → the entry's name
_LAWS: dict[type, Law] = {}


def register(
    name: str,
    factory: Callable[..., Controller],
    *,
    law: Law,
    summary: str = "",
    aliases: Iterable[str] = (),
    replace: bool = False,
) -> Entry:
    """Add a name to the catalogue (module docstring).

    Args:
        name: the catalogue name (unique without regard to case, among names and aliases).
        factory: ``factory(nominal, *, dt, **overrides)`` → a controller of ``law.controller_type``.
        law: the law its controllers follow; one class has one law.
        summary: one line for listings.
        aliases: other accepted spellings.
        replace: allow replacing an entry of the same name (and its aliases).

    Returns:
        The :class:`Entry`.

    The law's class gets the checked call ``controller(t, q, v, reference)``
    (:func:`~scara_pin.control.controller.checked_compute`) unless it defines ``__call__``.

    Raises:
        InvalidInputError: an empty or taken name or alias (naming it), a factory that is not
            callable, a class already registered with another law.
    """
    if not isinstance(name, str) or not name.strip():
        raise InvalidInputError("name", name, "a non-empty law name")
    if not callable(factory):
        raise InvalidInputError("factory", factory, "a callable factory(nominal, *, dt, **overrides)")
    if not isinstance(law, Law):
        raise InvalidInputError("law", law, "a scara_pin.control.registry.Law")
    entry = Entry(name=name, law=law, factory=factory, summary=str(summary), aliases=tuple(aliases))
    keys = [k.lower() for k in (name, *entry.aliases)]
    if len(set(keys)) != len(keys):
        raise InvalidInputError("aliases", entry.aliases, "spellings distinct from each other and from the name")
    for key in keys:
        owner = _KEYS.get(key)
        if owner is not None and not (replace and owner == name):
            raise InvalidInputError("name", key, f"a name not yet in the catalogue (it names {owner!r})")
    known = _LAWS.get(law.controller_type)
    if known is not None and known != law:
        raise InvalidInputError(
            "law", law, f"the law already registered for {law.controller_type.__name__} ({known.family})"
        )
    if name in _ENTRIES:
        for key in [k for k, v in _KEYS.items() if v == name]:
            del _KEYS[key]
    _give_checked_call(law.controller_type)
    _ENTRIES[name] = entry
    _KEYS.update(dict.fromkeys(keys, name))
    _LAWS[law.controller_type] = law
    return entry


def _give_checked_call(cls: type) -> None:
    """Give ``cls`` the checked call ``controller(t, q, v, reference)`` if it has no ``__call__``.

    The call is :meth:`~scara_pin.control.controller.CheckedCall.__call__`, the one the built-in
    controllers inherit, so that every registered law is checked the same way; a class with a
    ``__call__`` of its own keeps it.
    """
    if any("__call__" in vars(k) for k in cls.__mro__ if k is not object):
        return
    try:
        cls.__call__ = CheckedCall.__call__  # type: ignore[method-assign]
    except TypeError:  # an extension type: its instances keep compute only
        pass


def catalogue() -> tuple[str, ...]:
    """The registered names, sorted without regard to case (so independent of the import order)."""
    return tuple(sorted(_ENTRIES, key=str.lower))


def entry(name: str) -> Entry:
    """The catalogue entry of ``name`` or one of its aliases (any case).

    Raises:
        InvalidInputError: an unknown name, naming ``controller`` and listing the known ones.
    """
    key = _KEYS.get(name.lower()) if isinstance(name, str) else None
    if key is None:
        raise InvalidInputError("controller", name, f"one of the registered laws {list(catalogue())}")
    return _ENTRIES[key]


def resolve(name: str) -> str:
    """The catalogue name of ``name`` or an alias (:func:`entry`'s errors)."""
    return entry(name).name


def build(name: str, nominal: Robot, dt: float = 1e-3, **overrides: object) -> Controller:
    """A controller of the catalogue on its nominal robot (module docstring).

    Args:
        name: a catalogue name or alias (:func:`catalogue`).
        nominal: the controller's nominal robot (never the plant).
        dt: the sampling period the controller is built for [s] (laws without one ignore it).
        **overrides: the law's own keyword arguments (gains, exponents, options), replacing
            the entry's.

    Returns:
        The controller, its ``name`` the entry's name.

    Raises:
        InvalidInputError: an unknown name (the known listed), a robot that is not a Robot,
            an override the law does not take (its options listed); the law's own errors for
            bad values (GainError and the like).
    """
    as_robot("nominal", nominal)
    e = entry(name)
    as_robot("nominal", nominal, "the controller's nominal model, never the plant")
    options = e.options
    if options is not None:
        for key in overrides:
            if key not in options:
                raise InvalidInputError(key, overrides[key], f"an option of {e.name}: one of {list(options)}")
    controller = e.factory(nominal, dt=dt, **overrides)
    controller.name = e.name
    return controller


def law_of(controller: object) -> Law | None:
    """The registered law of ``controller`` (by its exact class), or None."""
    return _LAWS.get(type(controller))


def entries(names: Iterable[str]) -> tuple[Entry, ...]:
    """The entries of ``names`` (:func:`entry`), to send to another process (:func:`ensure`)."""
    return tuple(entry(n) for n in names)


def ensure(items: Iterable[Entry]) -> None:
    """Register, in this process, those of ``items`` (from :func:`entries`) it does not know yet."""
    for item in items:
        if item.name not in _ENTRIES:
            register(item.name, item.factory, law=item.law, summary=item.summary, aliases=item.aliases)


__all__ = [
    "Entry",
    "Law",
    "Linearisation",
    "StateLaw",
    "build",
    "catalogue",
    "ensure",
    "entries",
    "entry",
    "law_of",
    "register",
    "resolve",
]
