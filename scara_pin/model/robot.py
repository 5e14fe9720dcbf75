"""Robot: a Pinocchio model and data with a tool frame and nominal parameters.

:func:`load_urdf` loads any URDF into a :class:`Robot` (also those of example-robot-data, see
:func:`load_example_robot`); the SCARA of the paper is :func:`scara_pin.model.scara.load_scara`.
Each file is read once and checked (:mod:`scara_pin.model.urdf_check`: the document as
Pinocchio's parser sees it, limits, structure and physical consistency, with errors naming the
link); Pinocchio then builds the model from that checked document, not from the file, in a
thread of its own with :data:`PARSER_STACK_BYTES` of stack (its parser recurses once per level
of the tree, so the caller's thread stack, however small, does not bound the depth it loads).
"""

from __future__ import annotations

import logging
import os
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import pinocchio as pin

from .._optional import require
from .._validation import as_vector, boolean
from ..exceptions import InvalidInputError, URDFError, URDFLimitError, URDFMasslessBodyError
from .urdf_check import MAX_DOF, _dof_reason, checked_xml

log = logging.getLogger(__name__)

#: Stack of the thread in which Pinocchio parses a URDF [bytes]. Its parser recurses once per
#: level of the tree, about 2.2 kB a level (a 1 MB thread crashed near 500 levels), so the
#: :data:`~scara_pin.model.urdf_check.MAX_DEPTH` levels allowed need about 0.6 MB: 8 MB holds
#: them 14 times over, whatever stack the calling thread has.
PARSER_STACK_BYTES = 8 * 1024 * 1024
_STACK_LOCK = threading.Lock()  # threading.stack_size is process-wide: set, start, restore


#: A function of a :class:`Robot` giving its nominal parameters by name (see ``Robot.parameters``).
ParametersFn = Callable[["Robot"], Mapping[str, float]]

_NO_PARAMETERS: Mapping[str, float] = MappingProxyType({})


@dataclass(frozen=True, eq=False)
class Robot:
    """A robot: Pinocchio model and data, tool frame, nominal parameters.

    Thread safety: a Robot may be shared between threads. Every Pinocchio algorithm writes its
    results into a ``pin.Data``, so one data shared by two threads mixes their numbers; here
    :attr:`data` is per thread (a ``threading.local`` holding ``model.createData()``, made on a
    thread's first access), so two threads never write into the same one. The model itself is
    only read by the algorithms; editing it (``model.inertias[j] = …``) while another thread
    computes with it is the caller's to synchronise.

    Attributes:
        name: a short name.
        model: the Pinocchio model (joint order = ``model.names[1:]``).
        tool_frame: name of the frame whose position the task-space functions use.
        tool_frame_id: its index in ``model.frames``.
        source: the URDF path, or ``"<string>"``.
        package_dirs: directories searched for meshes (for visualisation).
        parameters_fn: how :attr:`parameters` is derived from the robot, or None (no named
            parameters). :func:`~scara_pin.model.scara.load_scara` sets
            :func:`~scara_pin.model.scara.scara_base_parameters`.
    """

    name: str
    model: pin.Model
    tool_frame: str
    tool_frame_id: int
    source: str
    package_dirs: tuple[str, ...] = ()
    parameters_fn: ParametersFn | None = field(default=None, repr=False)
    _local: threading.local = field(default_factory=threading.local, init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.model, pin.Model):
            raise InvalidInputError("model", self.model, "a pin.Model")
        for key in ("name", "tool_frame", "source"):
            if not isinstance(getattr(self, key), str):
                raise InvalidInputError(key, getattr(self, key), "a string")
        if not self.model.existFrame(self.tool_frame):
            raise InvalidInputError("tool_frame", self.tool_frame, "a frame of the model")
        if self.tool_frame_id != self.model.getFrameId(self.tool_frame):
            raise InvalidInputError("tool_frame_id", self.tool_frame_id, f"the index of {self.tool_frame!r}")
        if not (isinstance(self.package_dirs, tuple) and all(isinstance(d, str) for d in self.package_dirs)):
            raise InvalidInputError("package_dirs", self.package_dirs, "a tuple of directory names (str)")
        if self.parameters_fn is not None and not callable(self.parameters_fn):
            raise InvalidInputError("parameters_fn", self.parameters_fn, "None or a callable robot → parameters")

    @property
    def data(self) -> pin.Data:
        """This thread's Pinocchio data for ``model`` (scratch space of the algorithms).

        One per thread, created by ``model.createData()`` on the thread's first access and
        kept for the thread's lifetime; the same object at every access from that thread.
        An access costs about 0.1 µs (``benchmarks/bench_urdf.py``); hot loops may still read
        it once into a local.
        """
        try:
            return self._local.data
        except AttributeError:
            data = self._local.data = self.model.createData()
            return data

    @property
    def parameters(self) -> Mapping[str, float]:
        """Nominal parameters by name, read-only (for the SCARA: its eleven base parameters).

        Computed from the model at every access by ``parameters_fn`` (empty without one), so
        it is never stale: in-place edits of ``robot.model`` (``model.inertias[j] = …``,
        ``model.armature = …``), which Pinocchio gives no way to detect, show at the next
        access. A mapping read earlier is a snapshot and does not follow later edits. For the
        SCARA an access costs about 40 µs (checking the structure, then grouping the
        standard parameters); controllers read it once, at construction, not every tick.
        """
        if self.parameters_fn is None:
            return _NO_PARAMETERS
        return MappingProxyType(dict(self.parameters_fn(self)))

    @property
    def nq(self) -> int:
        """Size of a configuration vector."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of a velocity (and torque) vector."""
        return self.model.nv

    @property
    def joint_names(self) -> list[str]:
        """Names of the joints with degrees of freedom, in model order."""
        return [self.model.names[i] for i in range(1, self.model.njoints) if self.model.nvs[i] > 0]

    def copy(self, *, name: str | None = None) -> Robot:
        """An independent copy (own model and per-thread data), e.g. a plant to perturb.

        Its ``parameters`` follow its own model.

        Args:
            name: the copy's name (default: this robot's).

        Returns:
            A new :class:`Robot` sharing nothing mutable with this one.
        """
        model = self.model.copy()
        return Robot(
            name=name or self.name,
            model=model,
            tool_frame=self.tool_frame,
            tool_frame_id=self.tool_frame_id,
            source=self.source,
            package_dirs=self.package_dirs,
            parameters_fn=self.parameters_fn,
        )

    def __repr__(self) -> str:
        return (
            f"Robot(name={self.name!r}, nq={self.nq}, nv={self.nv}, "
            f"tool_frame={self.tool_frame!r}, source={self.source!r})"
        )


def as_robot(name: str, value: object, role: str = "", *, optional: bool = False) -> Robot | None:
    """``value`` itself if it is a :class:`Robot`, else InvalidInputError naming ``name``.

    The check of every public function that takes a robot (``robot``, ``nominal``, ``plant``),
    before anything reads ``value.model``: None, a string, a bare ``pin.Model`` or a path would
    otherwise end in AttributeError ``'model'`` deep inside the call.

    Args:
        name: the argument's name, for the message.
        value: the candidate.
        role: what the robot is for, for the message (e.g. ``"the simulated plant"``).
        optional: None is allowed too (a parameter ``Robot | None``, None meaning a default).

    Returns:
        ``value``.

    Raises:
        InvalidInputError: ``value`` is not a Robot (the message says what it is, and how to
            make a Robot from a path or a ``pin.Model``).
    """
    if isinstance(value, Robot) or (optional and value is None):
        return value
    expected = f"a scara_pin Robot ({role})" if role else "a scara_pin Robot"
    if optional:
        expected += " or None"
    if isinstance(value, pin.Model):
        detail = "a bare pin.Model: load the robot with load_urdf or load_scara"
    elif isinstance(value, str | os.PathLike):
        detail = "a path, not a robot: load it with load_urdf"
    else:
        detail = f"a {type(value).__name__}"
    raise InvalidInputError(name, value, expected, detail)


def load_urdf(
    path: str | os.PathLike[str],
    *,
    tool_frame: str | None = None,
    package_dirs: Sequence[str | os.PathLike[str]] = (),
    floating_base: bool = False,
    armature: Sequence[float] | np.ndarray | None = None,
    name: str | None = None,
    check: bool = True,
    parameters_fn: ParametersFn | None = None,
    mimic: bool = False,
) -> Robot:
    """Load a URDF into a :class:`Robot`.

    The file is always read as Pinocchio's parser reads it (namespaces, entities, includes) and
    its size, depth and tree structure checked (:func:`~scara_pin.model.urdf_check.check_urdf_limits`);
    ``check`` adds the rest of :func:`~scara_pin.model.urdf_check.check_urdf`. Pinocchio then
    builds the model from that checked document, in a thread with :data:`PARSER_STACK_BYTES` of
    stack: nothing that passes the check can crash the process, from any thread.

    Args:
        path: the URDF file.
        tool_frame: the frame used as the tool; default the last frame of the model (the
            deepest link of the last chain).
        package_dirs: where ``package://`` meshes are looked up (only for visualisation): a
            directory or a sequence of directories.
        floating_base: add a free-flyer root joint (then nq = nv + 1).
        armature: rotor inertias, shape (nv,) [kg·m² for revolute, kg for prismatic joints];
            URDF has no tag for them, so they are set on ``model.armature``. Default zeros.
        name: the robot's name (default: the URDF's).
        check: parse with yourdfpy and check the file first (see :func:`~scara_pin.model.urdf_check.check_urdf`).
        parameters_fn: derives ``Robot.parameters`` from the robot (default: none).
        mimic: load ``<mimic>`` joints as Pinocchio's mimic joints (nv then counts only the
            primary joints, and Pinocchio 4.1 has no forward dynamics or torque regressor for
            the model); without it a file with ``<mimic>`` is refused.

    Returns:
        The robot, its model built by Pinocchio.

    Raises:
        URDFError: the file is malformed (its subclasses: URDFLimitError, too large or too
            deep; URDFLoopError, not one tree; URDFMimicError, a ``<mimic>`` joint);
            URDFInertialError (also a PhysicalConsistencyError) when a link's inertial is
            physically impossible, URDFMasslessBodyError when a moving body has no mass.
        InvalidInputError: ``path`` not a path or no file, unknown tool frame, wrong armature
            shape; an option of the wrong type (:func:`robot_options`; ``check``,
            ``floating_base`` and ``mimic`` not bools), each named.
    """
    if not isinstance(path, str | os.PathLike):
        raise InvalidInputError("path", path, "a path (str or os.PathLike) to a URDF file")
    package_dirs = robot_options(tool_frame, package_dirs, name, parameters_fn)
    model = build_model(path, check=check, floating_base=floating_base, mimic=mimic)
    source = os.fspath(path)
    _check_body_masses(model, source)
    return finish_robot(model, source, tool_frame, package_dirs, armature, name, parameters_fn)


def robot_options(tool_frame: object, package_dirs: object, name: object, parameters_fn: object) -> tuple[str, ...]:
    """The options of a Robot checked before anything is built; the package directories as strings.

    A single path for ``package_dirs`` is one directory (``"/opt"`` was split into the
    directories ``"/"``, ``"o"``, ``"p"``, ``"t"``); ``tool_frame=5`` and ``package_dirs=5``
    reached Pinocchio's C++ signature errors, ``name=5`` was accepted.

    Raises:
        InvalidInputError: ``tool_frame`` or ``name`` not None or a string; ``package_dirs`` not
            a path or a sequence of paths (str or os.PathLike); ``parameters_fn`` not None or
            callable.
    """
    for key, value in (("tool_frame", tool_frame), ("name", name)):
        if value is not None and not isinstance(value, str):
            raise InvalidInputError(key, value, "None or a string")
    if isinstance(package_dirs, str | os.PathLike):
        package_dirs = (package_dirs,)
    if not (isinstance(package_dirs, Sequence) and all(isinstance(d, str | os.PathLike) for d in package_dirs)):
        raise InvalidInputError(
            "package_dirs", package_dirs, "a directory or a sequence of directories (str or os.PathLike)"
        )
    if parameters_fn is not None and not callable(parameters_fn):
        raise InvalidInputError("parameters_fn", parameters_fn, "None or a callable robot → parameters")
    return tuple(os.fspath(d) for d in package_dirs)


def build_model(
    path: str | os.PathLike[str] | None = None,
    *,
    xml: str | None = None,
    check: bool = True,
    floating_base: bool = False,
    mimic: bool = False,
) -> pin.Model:
    """Check a URDF and build its Pinocchio model from the checked document (module docstring).

    What :func:`load_urdf` (a file) and :func:`~scara_pin.model.scara.load_scara_from_xml`
    (a text) build on: :func:`~scara_pin.model.urdf_check.checked_xml`, then
    ``pin.buildModelFromXML`` of its result in a thread with :data:`PARSER_STACK_BYTES` of stack.

    Args:
        path: the URDF file. Exactly one of ``path`` and ``xml`` is given.
        xml: the URDF text.
        check: every check of :func:`~scara_pin.model.urdf_check.check_urdf`; False for those
            of :func:`~scara_pin.model.urdf_check.check_urdf_limits` (parsing, limits, tree).
        floating_base: add a free-flyer root joint.
        mimic: load ``<mimic>`` joints as Pinocchio's mimic joints.

    Returns:
        The model, with at most :data:`~scara_pin.model.urdf_check.MAX_DOF` degrees of freedom
        and no ``pin.Data`` made yet (body masses not checked here: :func:`load_urdf` does).

    Raises:
        URDFLimitError: more than :data:`~scara_pin.model.urdf_check.MAX_DOF` degrees of freedom.
        URDFError, InvalidInputError: as :func:`~scara_pin.model.urdf_check.check_urdf`, or
            Pinocchio refuses the checked document (the message gives its reason).
    """
    check, floating_base, mimic = (
        boolean("check", check),
        boolean("floating_base", floating_base),
        boolean("mimic", mimic),
    )
    text = checked_xml(path, xml=xml, mimic=mimic, full=check, floating_base=floating_base)
    source = "<string>" if path is None else os.fspath(path)
    args = (text, pin.JointModelFreeFlyer()) if floating_base else (text,)
    try:
        model = _with_parser_stack(lambda: pin.buildModelFromXML(*args, mimic=mimic))
    except (RuntimeError, ValueError) as exc:
        raise URDFError(source, None, f"Pinocchio cannot build a model from it: {exc}") from None
    if model.nv > MAX_DOF:  # counted from the joint types above; the model's own nv decides
        raise URDFLimitError(source, "degrees of freedom", model.nv, MAX_DOF, _dof_reason(model.nv))
    return model


def _with_parser_stack(build: Callable[[], pin.Model]) -> pin.Model:
    """``build()`` run in a new thread with :data:`PARSER_STACK_BYTES` of stack; its result or its error.

    Python sets a thread's stack size only process-wide (:func:`threading.stack_size`), so it
    is set, the thread started and the old size restored under a lock. Where the platform
    cannot set it, ``build`` runs in the calling thread (the depth limit
    :data:`~scara_pin.model.urdf_check.MAX_DEPTH` then needs about 0.6 MB of its stack).
    """
    box: dict[str, object] = {}

    def run() -> None:
        try:
            box["model"] = build()
        except BaseException as exc:  # handed to the caller's thread below
            box["error"] = exc

    with _STACK_LOCK:
        try:
            old = threading.stack_size(PARSER_STACK_BYTES)
        except (ValueError, RuntimeError):  # pragma: no cover - a platform without the setting
            old = None
        else:
            try:
                thread = threading.Thread(target=run, name="scara-pin-urdf-parser", daemon=True)
                thread.start()
            finally:
                threading.stack_size(old)
    if old is None:  # pragma: no cover
        return build()
    thread.join()
    if "error" in box:
        raise box["error"]  # type: ignore[misc]
    return box["model"]  # type: ignore[return-value]


def _check_body_masses(model: pin.Model, source: str) -> None:
    """Every body of the built model has mass > 0 (after Pinocchio merged the fixed links).

    :func:`~scara_pin.model.urdf_check.check_urdf` checks the file's bodies; this also covers
    a free-flyer base (the root link's body, which no URDF joint moves) and ``check=False``.

    Raises:
        URDFMasslessBodyError: naming the body's link and its joint.
    """
    for j in range(1, model.njoints):
        if not model.inertias[j].mass > 0:
            links = tuple(f.name for f in model.frames if f.parentJoint == j and f.type == pin.FrameType.BODY)
            raise URDFMasslessBodyError(source, links[0] if links else model.names[j], model.names[j], links[:1])


def finish_robot(
    model: pin.Model,
    source: str,
    tool_frame: str | None,
    package_dirs: Sequence[str | os.PathLike[str]],
    armature: Sequence[float] | np.ndarray | None,
    name: str | None,
    parameters_fn: ParametersFn | None,
) -> Robot:
    """A :class:`Robot` from a built Pinocchio model: armature set, tool frame checked.

    Args:
        model: the Pinocchio model (its ``armature`` is set in place).
        source: the URDF path, or ``"<string>"``.
        tool_frame: the frame used as the tool; None for the last frame of the model.
        package_dirs: where ``package://`` meshes are looked up (only for visualisation).
        armature: rotor inertias, shape (nv,) [kg·m² for revolute, kg for prismatic joints],
            or None to keep the model's.
        name: the robot's name (default: the model's).
        parameters_fn: derives ``Robot.parameters`` from the robot, or None.

    Returns:
        The robot (its per-thread ``data`` made on first access).

    Raises:
        InvalidInputError: wrong armature shape, a negative rotor inertia, or an unknown
            tool frame.
    """
    if armature is not None:
        arm = as_vector("armature", armature, model.nv)
        if np.any(arm < 0):
            raise InvalidInputError("armature", arm, "rotor inertias ≥ 0")
        model.armature = arm.copy()
    if tool_frame is None:
        tool_frame = model.frames[len(model.frames) - 1].name
    if not model.existFrame(tool_frame):
        raise InvalidInputError(
            "tool_frame", tool_frame, f"a frame of the model, one of {[f.name for f in model.frames]}"
        )
    return Robot(
        name=name or model.name,
        model=model,
        tool_frame=tool_frame,
        tool_frame_id=model.getFrameId(tool_frame),
        source=source,
        package_dirs=robot_options(tool_frame, package_dirs, name, parameters_fn),
        parameters_fn=parameters_fn,
    )


def load_example_robot(name: str, *, tool_frame: str | None = None) -> Robot:
    """A robot shipped by example-robot-data (e.g. ``"ur5"``, ``"panda"``, ``"solo12"``).

    Loaded through :func:`load_urdf` from the package's URDF, with a free-flyer base where the
    package declares one, and ``<mimic>`` joints as Pinocchio's mimic joints (panda's second
    finger mimics the first: nv = 8, and Pinocchio has no forward dynamics for it).

    Args:
        name: the robot's name in example-robot-data's ``ROBOTS``.
        tool_frame: the frame used as the tool; default the last frame of the model.

    Returns:
        The robot, named ``name``.

    Raises:
        MissingDependencyError: example-robot-data is not installed (extra ``examples``).
        InvalidInputError: ``name`` is not one of example-robot-data's robots.
    """
    ROBOTS = require("example_robot_data.robots_loader", "examples", purpose="load_example_robot").ROBOTS

    if not isinstance(name, str) or name not in ROBOTS:
        raise InvalidInputError("name", name, f"a robot of example-robot-data, one of {sorted(ROBOTS)}")
    loader = ROBOTS[name]()
    return load_urdf(
        loader.df_path,
        tool_frame=tool_frame,
        # "package://example-robot-data/robots/..." resolves against model_path/../.. (as the
        # package's own loader does); model_path itself is kept for plain relative lookups.
        package_dirs=[loader.model_path, os.path.normpath(os.path.join(loader.model_path, "..", ".."))],
        floating_base=bool(loader.free_flyer),
        name=name,
        mimic=True,
    )
