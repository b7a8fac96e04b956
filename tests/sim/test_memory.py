"""netsus.sim._memory.float_block: views of one allocation, aligned, independent, right shapes."""
import numpy as np

from netsus.sim._memory import float_block


def test_views_have_the_shapes_do_not_overlap_and_are_aligned():
    shapes = [(3, 5), (7,), (1, 2), (4, 1, 3), (0,)]
    arrays = float_block(*shapes)
    assert [a.shape for a in arrays] == shapes
    base = arrays[0].base
    for a in arrays:
        assert a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable
        if a.size:                                 # (numpy gives empty arrays their own pointer)
            assert a.ctypes.data % 64 == 0
            assert a.base is base                  # one allocation
    for k, a in enumerate(arrays):
        a[...] = k
    for k, a in enumerate(arrays):                  # writing one never touched another
        assert np.all(a == k)


def test_all_finite_against_the_elementwise_check():
    from netsus.sim._setup import all_finite

    rng = np.random.default_rng(0)
    for bad in (np.nan, np.inf, -np.inf):
        a = rng.standard_normal((50, 4))
        assert all_finite(a)
        a[17, 2] = bad
        assert not all_finite(a)
    huge = np.full(10, 1e308)                      # finite, but the sum overflows
    with np.errstate(over="ignore"):
        assert all_finite(huge) and not np.isfinite(huge.sum())
    mixed = np.array([np.inf, -np.inf, 1.0])       # the sum is NaN, not inf
    assert not all_finite(mixed)
