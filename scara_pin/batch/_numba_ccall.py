"""Call a C function by its address from compiled code (numba ``intrinsic``): how the kernel reaches the implicit step.

``call_c(address, args)`` calls the function at ``address`` (an integer, e.g. a ``cfunc``'s
``.address``) with the elements of the tuple ``args``, and returns its int64 result: an array
is passed as its data pointer (C order is the caller's to guarantee), a float as a double, an
integer or a bool as an int64. The address is a run-time value, so a function that uses
``call_c`` neither compiles the callee nor keeps its address in its machine code, and numba can
cache it. The callee's C signature must match exactly (``_numba_implicit_c.SIGNATURE`` for the
kernel); a wrong address or signature is undefined behaviour, so only
:func:`scara_pin.batch.numba_engine.run_kernel` passes one.
"""

# ruff: noqa: ANN001, ANN202  (a numba intrinsic: numba types the arguments at the call)
from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core.errors import TypingError
from numba.extending import intrinsic

_I64, _F64 = ir.IntType(64), ir.DoubleType()


@intrinsic
def call_c(typingctx, address, args):
    """int64 ``f(*args)`` for the C function ``f`` at ``address`` (module docstring)."""
    if not isinstance(address, types.Integer) or not isinstance(args, types.BaseTuple):
        raise TypingError("call_c(address, args): an integer address and a tuple of arguments")
    for ty in args.types:
        if not isinstance(ty, types.Array | types.Float | types.Integer | types.Boolean):
            raise TypingError(f"call_c: cannot pass {ty} to a C function")
        if isinstance(ty, types.Array) and ty.layout != "C":
            raise TypingError(f"call_c: an array passed by pointer must be C-contiguous, got {ty}")

    def codegen(context, builder, signature, llargs):
        address_value, packed = llargs
        values, kinds = [], []
        for i, ty in enumerate(signature.args[1].types):
            value = builder.extract_value(packed, i)
            if isinstance(ty, types.Array):
                data = context.make_array(ty)(context, builder, value).data
                kinds.append(data.type)
                values.append(data)
            elif isinstance(ty, types.Float):
                kinds.append(_F64)
                values.append(builder.fpext(value, _F64) if ty.bitwidth < 64 else value)
            else:  # an integer or a bool, widened to int64
                kinds.append(_I64)
                wide = builder.zext if isinstance(ty, types.Boolean) or not ty.signed else builder.sext
                values.append(value if value.type == _I64 else wide(value, _I64))
        function = builder.inttoptr(address_value, ir.FunctionType(_I64, kinds).as_pointer())
        return builder.call(function, values)

    return types.int64(address, args), codegen
