"""`BufferedFunction`: a CasADi function on held numpy buffers gives a `Function` call's numbers."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from codesign.solvers.buffered import BufferedFunction


@pytest.fixture(scope="module")
def function() -> ca.Function:
    """Two dense inputs; a sparse output (a Jacobian) and a scalar one."""
    x, p = ca.MX.sym("x", 4), ca.MX.sym("p", 3)
    g = ca.vertcat(ca.sin(x[0]) * p[0], x[1] * x[2] + p[1], ca.exp(x[3]) - p[2])
    return ca.Function("f", [x, p], [ca.jacobian(g, x), ca.sumsqr(g) / 3.0])


def test_outputs_are_the_calls_nonzeros_bit_for_bit(function) -> None:
    rng = np.random.default_rng(3)
    buffered = BufferedFunction(function)
    for _ in range(5):
        x, p = rng.normal(size=4), rng.normal(size=3)
        jacobian, value = buffered(x, p)
        expected = function(x, p)
        assert np.array_equal(jacobian, np.asarray(expected[0].nonzeros()))
        assert jacobian.size == function.nnz_out(0) < 12  # nonzeros only
        assert value[0] == float(expected[1])


def test_bound_inputs_stay_until_bound_again(function) -> None:
    buffered = BufferedFunction(function)
    x, p, other = np.arange(4.0), np.array([1.0, 2.0, 3.0]), np.array([-1.0, 0.5, 2.0])
    buffered.bind(1, p)
    p[:] = 0.0  # the values are copied in, not the caller's array kept
    assert buffered(x)[1][0] == float(function(x, [1.0, 2.0, 3.0])[1])
    assert buffered(x, other)[1][0] == float(function(x, other)[1])
    assert buffered(x)[1][0] == float(function(x, other)[1])  # the last given value stays


def test_returned_outputs_are_fresh_arrays(function) -> None:
    buffered = BufferedFunction(function)
    first = buffered(np.zeros(4), np.ones(3))[1]
    buffered(np.ones(4), np.ones(3))
    assert first[0] == float(function(np.zeros(4), np.ones(3))[1])


def test_a_wrong_size_or_count_is_refused(function) -> None:
    buffered = BufferedFunction(function)
    with pytest.raises(ValueError, match="input 0 has 4 entries, got 3"):
        buffered(np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="input 1 has 3 entries, got 1"):
        buffered(np.zeros(4), 1.0)  # a Function call would broadcast it; a slip here
    with pytest.raises(ValueError, match="takes 2 inputs"):
        buffered(np.zeros(4), np.zeros(3), np.zeros(1))


def test_a_sparse_input_is_refused() -> None:
    x = ca.MX.sym("x", ca.Sparsity.diag(3))
    with pytest.raises(ValueError, match="not dense"):
        BufferedFunction(ca.Function("g", [x], [ca.sum1(ca.sum2(x))]))


class _Raising(ca.Callback):
    def __init__(self) -> None:
        ca.Callback.__init__(self)
        self.construct("raising", {})

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 1

    def eval(self, arg: list) -> list:
        raise ValueError("no number here")


def test_a_failing_evaluation_raises_as_a_call_does() -> None:
    raising = _Raising()
    x = ca.MX.sym("x")
    function = ca.Function("h", [x], [raising(x) + x])
    with pytest.raises(RuntimeError):
        function(1.0)
    with pytest.raises(RuntimeError):
        BufferedFunction(function)(np.ones(1))
