"""Exceptions raised by scara-pin.

Every error is a :class:`ScaraPinError`, and every error carries the values that caused it
as attributes, so that a caller can react to them and a reader can see them in the message.
Input errors also derive from :class:`ValueError`, run-time failures from
:class:`RuntimeError`, so that code written against the standard exceptions keeps working.

The tree says what went wrong::

    ScaraPinError
    ├── InvalidInputError (ValueError)      an argument has the wrong value
    │   ├── ShapeError                       … the wrong shape
    │   ├── NonFiniteError                   … NaN or infinite entries
    │   │   └── NonFiniteResultError         … finite inputs, a non-finite result
    │   ├── GainError                        … a controller gain out of range
    │   ├── UnreachableTargetError           … a target outside the workspace
    │   ├── SingularityError                 … a target at a singularity
    │   ├── NotAScaraError                   … a robot without the SCARA's structure
    │   ├── ResultFileError                  … a saved result that save did not write
    │   ├── RunLimitError                    … a run beyond a stated resource bound
    │   └── MeshError                        … a visual mesh that does not load
    │       └── UnsafeMeshError              … a mesh outside the robot's directories
    ├── URDFError (ValueError)               a URDF file is malformed
    │   ├── URDFLimitError                   … too large or too deep to load safely
    │   ├── URDFLoopError                    … its joints do not form one tree
    │   ├── URDFMimicError                   … it has <mimic> joints (not supported)
    │   └── URDFInertialError *              … its own <inertial> is impossible
    │       └── URDFMasslessBodyError        … a moving body without mass
    ├── PhysicalConsistencyError (ValueError) inertial parameters no rigid body has
    │   └── URDFInertialError *
    ├── SimulationDivergedError (RuntimeError)  a run failed: when and which joint
    │   └── JointLimitError                  … a joint left its position limit
    ├── ImplicitSolverError (RuntimeError)   the implicit sliding step did not converge
    ├── StudyInterruptedError (RuntimeError) a study stopped: what was lost, what is kept, how to resume
    ├── ViewerError (RuntimeError)           the meshcat server or viewer failed
    └── MissingDependencyError (ImportError) an optional extra is not installed

    * one class with both parents; URDFError and PhysicalConsistencyError share a private
      base that carries source, element, fault and value.

A parameter set that no rigid body realises (a perturbed plant's base parameters, say) is a
:class:`PhysicalConsistencyError` and not a URDF problem. When the impossible inertial is
read from a URDF, :func:`~scara_pin.model.urdf_check.check_urdf` raises
:class:`URDFInertialError`, a subclass of both, so that ``except URDFError`` (the file is bad)
and ``except PhysicalConsistencyError`` (the body is impossible) both catch it.
:class:`NotAScaraError` is an :class:`InvalidInputError` of the argument ``robot``: code that
catches bad arguments keeps catching it.
"""

from __future__ import annotations

import reprlib

import numpy as np


def _short(value: object) -> str:
    """A compact text for a value in an error message (arrays and long or deep values abbreviated).

    Not ``repr``: a 4,097-character path would fill the message, and a list nested 10,000 deep
    exhausts the stack. :mod:`reprlib` bounds both (its ``...`` marks what was left out).
    """
    if isinstance(value, np.ma.MaskedArray):  # its masked entries shown as --, not their data
        return str(value) if value.size <= 12 else f"a masked array of shape {value.shape}"
    if isinstance(value, np.ndarray):
        return np.array2string(value, precision=6, threshold=12, max_line_width=120)
    text = _REPR.repr(value)
    if "\n" in text:  # an object whose repr is a report (a pin.Model's): its type and first line
        text = f"<{type(value).__name__}: {text.split(chr(10), 1)[0].strip()} …>"
    return text


def _repr() -> reprlib.Repr:
    out = reprlib.Repr()  # keyword arguments only from Python 3.12
    out.maxlevel, out.maxlist, out.maxtuple, out.maxdict, out.maxset = 4, 12, 12, 8, 8
    out.maxstring, out.maxother, out.maxlong = 200, 200, 60
    return out


_REPR = _repr()


def _count(x: float) -> str:
    """A count or bound for a message: an integer in full, else 6 significant digits."""
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e18 else f"{x:.6g}"


class ScaraPinError(Exception):
    """Base class of every error raised by scara-pin."""


class InvalidInputError(ScaraPinError, ValueError):
    """An argument of a public function has the wrong value.

    Attributes:
        argument: name of the argument.
        value: the value received.
        expected: what was expected, in words.
        detail: more about what is wrong, in words (may be empty).
    """

    def __init__(self, argument: str, value: object, expected: str, detail: str = "") -> None:
        self.argument = argument
        self.value = value
        self.expected = expected
        self.detail = detail
        msg = f"{argument}: expected {expected}, got {_short(value)}"
        if detail:
            msg += f" ({detail})"
        super().__init__(msg)


class ShapeError(InvalidInputError):
    """An array argument has the wrong shape."""


class NonFiniteError(InvalidInputError):
    """An array argument holds NaN or infinite entries."""


class NonFiniteResultError(NonFiniteError):
    """Finite inputs gave a non-finite result: they are beyond the model's numerical range.

    Raised by the checked public functions of :mod:`scara_pin.model` (e.g. an acceleration of
    1e154 makes products overflow). ``argument`` names the inputs, ``value`` is the largest
    magnitude among their entries.

    Attributes:
        function: the function that computed the result, e.g. ``"inverse_dynamics"``.
        magnitude: the largest |entry| of the inputs (also ``value``).
    """

    def __init__(self, function: str, arguments: tuple[str, ...], magnitude: float) -> None:
        self.function = function
        self.magnitude = magnitude
        super().__init__(
            ", ".join(arguments),
            magnitude,
            "inputs within the model's numerical range (the largest |entry| is shown)",
            f"{function}: finite inputs gave a non-finite result: the inputs are beyond the model's numerical range",
        )


class GainError(InvalidInputError):
    """A controller gain is invalid (not positive definite, exponent out of range, ...)."""


class _SourcedError(ScaraPinError, ValueError):
    """Common base of :class:`URDFError` and :class:`PhysicalConsistencyError`.

    A fault of one element (link, joint) of a source (a file, ``"<string>"`` or
    ``"<parameters>"``).
    """

    def __init__(self, source: str, element: str | None, fault: str, *, value: object = None) -> None:
        self.source = source
        self.element = element
        self.fault = fault
        self.value = value
        where = f" {element!r}:" if element else ""
        super().__init__(f"{source}:{where} {fault}")


class URDFError(_SourcedError):
    """A URDF file is malformed (XML, structure, limits) or Pinocchio cannot build it.

    Attributes:
        source: the file (or "<string>") that was read.
        element: the link or joint at fault (None for the whole file).
        fault: what is wrong, in words.
        value: the offending value, when there is one (else None).
    """


class URDFLimitError(URDFError):
    """A URDF is larger or deeper than scara-pin loads (see :mod:`scara_pin.model.urdf_check`).

    The limits stay well below where Pinocchio's recursive URDF parser overflows the stack and
    crashes the process (near 3,700 links in a chain with an 8 MB stack), and where a
    ``pin.Data`` of the model no longer fits in memory.

    Attributes:
        quantity: what was counted: ``"bytes"``, ``"XML nesting"``, ``"links"``, ``"joints"``,
            ``"depth"`` or ``"degrees of freedom"``.
        count: how many the file has (for ``"depth"``: at least this many).
        limit: the largest number allowed.
    """

    def __init__(self, source: str, quantity: str, count: int, limit: int, reason: str) -> None:
        self.quantity = quantity
        self.count = count
        self.limit = limit
        super().__init__(source, None, f"{quantity}: expected at most {limit}, got {count} ({reason})", value=count)


class URDFLoopError(URDFError):
    """A URDF's joints do not form one tree.

    A link with two parents, a joint from a link to itself, no root, or links in a cycle
    detached from the root. ``element`` is the link or joint.
    """


class URDFMimicError(URDFError):
    """A URDF has a ``<mimic>`` joint, which scara-pin refuses (``element`` is that joint).

    Attributes:
        mimicked: the name of the joint it mimics (also ``value``).
    """

    def __init__(self, source: str, element: str, mimicked: str, fault: str) -> None:
        self.mimicked = mimicked
        super().__init__(source, element, fault, value=mimicked)


class PhysicalConsistencyError(_SourcedError):
    """Inertial parameters that no rigid body can have (mass ≤ 0, inertia not PD, triangle).

    Raised for parameter sets (e.g. a perturbed plant's base parameters) as well as, through
    :class:`URDFInertialError`, for a URDF's ``<inertial>``.

    Attributes:
        source: where the parameters came from: a file, "<string>" or "<parameters>".
        element: the link (or joint, for a rotor inertia) at fault, or None.
        fault: what is wrong, in words, with the numbers.
        value: the offending value (a mass, eigenvalues, a bound), or None.
    """


class URDFInertialError(URDFError, PhysicalConsistencyError):
    """A URDF's own ``<inertial>`` is physically impossible.

    Both a bad file and an impossible body (see the module docstring).
    """


class URDFMasslessBodyError(URDFInertialError):
    """A body moved by a joint has no mass (no ``<inertial>``, or mass 0).

    Its joint's row of M(q) can vanish, and forward dynamics returns NaN. ``element`` is the
    moving link; links fixed to it belong to its body and are counted with it.

    Attributes:
        joint: the joint that moves the body.
        links: the links of the body (the moving link, then those fixed to it).
    """

    def __init__(self, source: str, link: str, joint: str, links: tuple[str, ...]) -> None:
        self.joint = joint
        self.links = links
        fixed = f" and the links fixed to it {list(links[1:])}" if len(links) > 1 else ""
        super().__init__(
            source,
            link,
            f"the body moved by joint {joint!r} (this link{fixed}) has no mass: M(q) would be singular "
            "and forward dynamics NaN; expected an <inertial> with mass > 0",
            value=0.0,
        )


class NotAScaraError(InvalidInputError):
    """A robot lacks the SCARA's structure (joints RZ, RZ, RZ, PZ in a chain, parallel axes).

    Attributes:
        robot: the robot's name (also ``value``).
        found: what the model has instead, in words (also in ``detail``).
    """

    def __init__(self, robot: str, expected: str, found: str) -> None:
        self.robot = robot
        self.found = found
        super().__init__("robot", robot, expected, f"not a SCARA: {found}")


class UnreachableTargetError(InvalidInputError):
    """A task-space target lies outside the robot's workspace.

    Attributes:
        bound: which bound is violated, e.g. "outer reach" or "q4 upper limit".
        limit: the value of that bound [m or rad].
    """

    def __init__(self, argument: str, value: object, bound: str, limit: float, detail: str = "") -> None:
        self.bound = bound
        self.limit = limit
        super().__init__(argument, value, f"a reachable target ({bound} {limit:.6g})", detail)


class ResultFileError(InvalidInputError):
    """A file read as a saved result is not one :meth:`~scara_pin.sim.results.SimulationResult.save` wrote.

    An :class:`InvalidInputError` of the argument ``path`` whose ``value`` is the file; the
    message names the field (an array, ``_scalars``, ``meta``, a zip member) and the fault.

    Attributes:
        path: the file, as given.
        field: the member or field at fault (``"q"``, ``"dt"``, ``"meta['dt']"``, ``"fine_t"``),
            or None for the whole file.
        fault: what is wrong, in words, with the values.
    """

    def __init__(self, path: str, field: str | None, fault: str) -> None:
        self.path = path
        self.field = field
        self.fault = fault
        super().__init__(
            "path", path, "a .npz file written by SimulationResult.save", f"{field}: {fault}" if field else fault
        )


class RunLimitError(InvalidInputError):
    """A run asks for more than a stated resource bound; refused before it starts.

    The bounds are constants of :mod:`scara_pin.sim.simulator` (``MAX_TICKS``, ``MAX_SUBSTEPS``,
    ``MAX_WORK``, ``MAX_OUTPUT_BYTES``; the delay is bounded by the run's own ticks).

    Attributes:
        quantity: what was counted, e.g. ``"ticks"``, ``"substeps"``, ``"work"`` (ticks ×
            substeps × nv), ``"output bytes"``, ``"delay ticks"``.
        count: how much the run asks for.
        limit: the bound.
    """

    def __init__(self, argument: str, value: object, quantity: str, count: float, limit: float, detail: str) -> None:
        self.quantity = quantity
        self.count = count
        self.limit = limit
        super().__init__(
            argument, value, f"{quantity} at most {_count(limit)}", f"{quantity} {_count(count)}; {detail}"
        )


class SingularityError(InvalidInputError):
    """A configuration or target is at (or too near) a kinematic singularity."""


class SingularityWarning(UserWarning):
    """A configuration or target is near a kinematic singularity (conditioning is poor)."""


class SimulationDivergedError(ScaraPinError, RuntimeError):
    """A simulation left its admissible region: non-finite state or error beyond a bound.

    Attributes:
        time: simulation time at which the divergence was detected [s].
        joint: index of the first offending joint (0-based), or None.
        value: the offending value.
        reason: what was detected.
    """

    def __init__(self, time: float, joint: int | None, value: object, reason: str) -> None:
        self.time = time
        self.joint = joint
        self.value = value
        self.reason = reason
        where = f"joint {joint + 1} (index {joint})" if joint is not None else "state"
        super().__init__(f"simulation diverged at t = {time:.6g} s, {where}: {reason} (value {_short(value)})")


class ImplicitSolverError(ScaraPinError, RuntimeError):
    """The implicit terminal sliding step did not reach its tolerance in its iteration budget.

    Raised by :func:`~scara_pin.control.implicit_sliding.implicit_sliding_step` (and so by
    :class:`~scara_pin.control.implicit_sliding.ImplicitTerminalSlidingController`).

    Attributes:
        iterations: the Newton iterations spent.
        residual: the last optimality residual ‖∇F(σ)‖∞ [N·m | N].
        tolerance: the residual it had to reach [N·m | N].
    """

    def __init__(self, iterations: int, residual: float, tolerance: float) -> None:
        self.iterations = iterations
        self.residual = residual
        self.tolerance = tolerance
        super().__init__(
            f"implicit sliding step: residual {residual:.3g} above the tolerance {tolerance:.3g} after "
            f"{iterations} Newton iterations"
        )


class StudyInterruptedError(ScaraPinError, RuntimeError):
    """A study stopped before its end; the chunks it finished are kept, and the same call resumes it.

    Raised by :func:`~scara_pin.study.robustness.run_study` when its Dask scheduler goes away,
    when a chunk's task kills every worker that runs it, or when a file of the output directory
    cannot be written (a full disk, a file-size limit). Every chunk the directory's manifest
    lists is whole; running the same study into the same directory again keeps those chunks
    and runs the others only.

    Attributes:
        out: the study's output directory.
        lost: what was lost, in words (the scheduler, the file that could not be written, the
            chunk whose workers died).
        path: the scheduler's address, or the file's path, or the chunk's file.
        kept: the chunks finished and listed in the manifest, kept for the resume.
        total: the study's chunks.
        remedy: what to do before running the study again.
    """

    def __init__(self, out: str, lost: str, path: str, kept: int, total: int, remedy: str) -> None:
        self.out = out
        self.lost = lost
        self.path = path
        self.kept = kept
        self.total = total
        self.remedy = remedy
        super().__init__(
            f"study in {out} stopped: {lost}. {kept} of its {total} chunks are finished and kept; {remedy}, then "
            f"run the same study into {out} again: it keeps them and runs the other {total - kept}"
        )


class ViewerError(ScaraPinError, RuntimeError):
    """The meshcat viewer failed: the server did not start, did not answer, or went away.

    Attributes:
        url: the meshcat server's ZeroMQ URL, or None if there is none (yet).
        reason: what went wrong.
    """

    def __init__(self, url: str | None, reason: str) -> None:
        self.url = url
        self.reason = reason
        where = f" ({url})" if url else ""
        super().__init__(f"meshcat viewer{where}: {reason}")


class MissingDependencyError(ScaraPinError, ImportError):
    """An optional dependency is not installed; the message names the extra that installs it.

    ``import scara_pin`` needs only pin, numpy, scipy and yourdfpy; the viewer, the plots, the
    example robots and the CLI's progress bars need the extras ``viz``, ``plots``, ``examples``
    and ``progress`` (``all`` installs every one).

    Attributes:
        module: the module that could not be imported, e.g. ``"meshcat"``.
        extra: the scara-pin extra that installs it, e.g. ``"viz"``.
        purpose: what needed it, in words (may be empty).
    """

    def __init__(self, module: str, extra: str, purpose: str = "") -> None:
        self.module = module
        self.extra = extra
        self.purpose = purpose
        missing = f"{purpose} needs {module}, which is not installed" if purpose else f"{module} is not installed"
        super().__init__(f"{missing}: pip install 'scara-pin[{extra}]'", name=module)


class MeshError(InvalidInputError):
    """A robot's visual mesh cannot be shown: it does not load, or it is refused.

    An :class:`InvalidInputError` of the argument ``robot`` whose ``value`` is the mesh's
    filename as the URDF writes it.

    Attributes:
        urdf: the robot's URDF file.
        mesh: the mesh's filename as the URDF writes it (also ``value``).
    """

    def __init__(self, urdf: str, mesh: str, expected: str, detail: str = "") -> None:
        self.urdf = urdf
        self.mesh = mesh
        super().__init__("robot", mesh, expected, detail)


class UnsafeMeshError(MeshError):
    """A visual mesh resolves outside the URDF's directory and the robot's package directories.

    The viewer would read the file and put its bytes in the scene (and in an exported page);
    ``allow_meshes_outside=True`` is the explicit opt-in.

    Attributes:
        path: where the mesh resolves (symbolic links followed).
        allowed: the directories meshes may be in.
    """

    def __init__(self, urdf: str, mesh: str, path: str, allowed: tuple[str, ...]) -> None:
        self.path = path
        self.allowed = tuple(allowed)
        super().__init__(
            urdf,
            mesh,
            f"visual meshes inside the URDF's directory or the robot's package directories ({', '.join(allowed)})",
            f"{mesh!r} in {urdf} resolves to {path}; pass allow_meshes_outside=True to read it anyway",
        )


class JointLimitError(SimulationDivergedError):
    """A plant's joint left its position limit during :func:`~scara_pin.sim.simulator.simulate`.

    Raised under the default policy :attr:`~scara_pin.sim.simulator.JointLimits.RAISE`; a
    :class:`SimulationDivergedError`, so that code catching a failed run keeps catching it.

    Attributes:
        time: the end of the RK4 substep (or the tick of a kick) at which it was detected [s].
        joint: index of the joint in q̇ (0-based).
        name: the joint's name in the model.
        value: the joint's position q_i [rad | m].
        bound: the limit it crossed [rad | m].
        side: ``"lower"`` or ``"upper"``.
    """

    def __init__(self, time: float, joint: int, name: str, value: float, bound: float, side: str) -> None:
        self.time = time
        self.joint = joint
        self.name = name
        self.value = value
        self.bound = bound
        self.side = side
        self.reason = f"position {value:.9g} beyond the {side} limit {bound:.9g} [rad | m]"
        ScaraPinError.__init__(
            self,
            f"joint {name!r} (index {joint}) left its {side} limit at t = {time:.6g} s: q = {value:.9g} beyond "
            f"{bound:.9g} [rad | m] (simulate(joint_limits=JointLimits.HARD_STOP or JointLimits.IGNORE) to go on)",
        )
