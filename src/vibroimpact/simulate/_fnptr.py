"""Calls of a compiled model function by its address, for the generic kernels (numba only).

The generic kernel modules (``codegen.generic_module``) are compiled once for every model: the
model's ``rhs(t, s, v, p)`` and ``rate(t, s, v, p)`` reach them as the machine addresses of
their compiled code (int64 arguments, resolved at run time, so the kernels' on-disk cache does
not depend on the model), and :func:`call_at` calls such an address with numba's own calling
convention, as a first-class function value of numba would (its jit address), without the
run-time checks of one. The arithmetic is the model function's own: the same operations as
when the function is inlined into a specialised kernel.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.extending import intrinsic

#: the argument types of a model function: t, s, v and the parameter values
ARGS = (types.float64, types.float64, types.float64, types.Array(types.float64, 1, "C"))
SIGNATURE = types.float64(*ARGS)


def address(dispatcher) -> int:
    """The address of ``dispatcher``'s machine code for :data:`SIGNATURE` (compiled, or loaded
    from numba's cache, here); valid while the dispatcher lives."""
    dispatcher.compile(ARGS)  # as a call from Python would: the same entry of numba's cache
    cres = dispatcher.get_compile_result(SIGNATURE)
    return cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name)


@intrinsic
def call_at(typingctx, addr, t, s, v, p):
    """``f(t, s, v, p)`` for the model function ``f`` compiled at address ``addr`` (see
    :func:`address`); any other argument types are refused at compile time, since the callee
    was compiled for :data:`ARGS` exactly."""
    if addr != types.int64 or (t, s, v, p) != ARGS:
        return None

    def codegen(context, builder, signature, args):
        fnty = context.call_conv.get_function_type(types.float64, ARGS)
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        status, res = context.call_conv.call_function(builder, fn, types.float64, ARGS,
                                                      args[1:])
        with cgutils.if_unlikely(builder, status.is_error):
            context.call_conv.return_status_propagate(builder, status)
        return res

    return types.float64(types.int64, *ARGS), codegen
