"""A small thread-safe LRU of finished answers, keyed by (KB digest, route, request body).

Translation is a pure function of the knowledge-base snapshot and the request body, so the
encoded answer of an identical body can be served again as long as the same snapshot serves.
The digest in the key makes a reload invalidate every entry at once (old entries age out).

Why not ``cachetools.LRUCache``: it bounds one measure (entries, or a ``getsizeof`` cost), and
this cache must hold both an entry count and a byte budget; it is not thread-safe either, so
the lock would stay. The LRU itself is ``OrderedDict.move_to_end`` / ``popitem``.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

Key = tuple[str, str, bytes]


class AnswerCache:
    """At most ``size`` answers and ``budget`` [bytes] of keys plus answers (``size`` 0: off)."""

    def __init__(self, size: int, budget: int = 32 * 2**20) -> None:
        self.size = size
        self.budget = budget
        self._entries: OrderedDict[Key, bytes] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    @staticmethod
    def _cost(key: Key, value: bytes) -> int:
        return sum(len(part) for part in key) + len(value)

    def get(self, key: Key) -> bytes | None:
        if not self.size:
            return None
        with self._lock:
            value = self._entries.get(key)
            if value is not None:
                self._entries.move_to_end(key)
            return value

    def put(self, key: Key, value: bytes) -> None:
        cost = self._cost(key, value)
        if not self.size or cost > self.budget:
            return
        with self._lock:
            old = self._entries.pop(key, None)
            if old is not None:
                self._bytes -= self._cost(key, old)
            self._entries[key] = value
            self._bytes += cost
            while len(self._entries) > self.size or self._bytes > self.budget:
                old_key, old_value = self._entries.popitem(last=False)
                self._bytes -= self._cost(old_key, old_value)

    def __len__(self) -> int:
        return len(self._entries)

    @property
    def bytes(self) -> int:
        """[bytes] held now."""
        return self._bytes
