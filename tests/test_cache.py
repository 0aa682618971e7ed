"""The bounded cache behind the per-structure caches (ridecore._cache)."""

from __future__ import annotations

from ridecore._cache import BoundedCache


class _Owner:
    pass


def test_entries_are_found_only_for_their_owner():
    cache = BoundedCache(4)
    a, b = _Owner(), _Owner()
    cache.put(("rows", id(a)), "value of a", a)
    assert cache.get(("rows", id(a)), a) == "value of a"
    # a different object under the same key (an id reused after collection) misses
    assert cache.get(("rows", id(a)), b) is None
    assert cache.get(("other",)) is None


def test_the_oldest_entry_is_evicted_first_and_the_size_is_bounded():
    cache = BoundedCache(3)
    for k in range(5):
        cache.put(k, k * 10)
    assert len(cache) == 3
    assert cache.get(0) is None and cache.get(1) is None
    assert [cache.get(k) for k in (2, 3, 4)] == [20, 30, 40]
