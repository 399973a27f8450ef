"""A search tree whose arrays grow with the nodes it holds (RRT, RRT-Connect).

Preallocating ``max_nodes`` rows made memory follow the budget rather than the search: ``max_nodes =
1e8`` allocated 0.8 GB of parents (plus ``1e8 x dim`` node coordinates) before the first sample. Here
the capacity starts at :data:`INITIAL_CAPACITY` rows (or ``limit``, if smaller) and doubles when full,
never beyond ``limit``: memory is at most twice what the nodes use, and appending stays amortised O(1).
"""
from __future__ import annotations

import numpy as np

__all__ = ["Tree", "INITIAL_CAPACITY"]

#: rows allocated up front (about 50 kB in 6-D): most searches on the bundled worlds never grow
INITIAL_CAPACITY = 1024


class Tree:
    """Nodes ``(n, dim)`` and parent indices ``(n,)`` (``-1`` for the root), appended one at a time.

    Parameters
    ----------
    root : (dim,) the first node
    limit : int, the most nodes the tree may ever hold (``max_nodes``); :meth:`add` beyond it raises
    """

    def __init__(self, root: np.ndarray, limit: int) -> None:
        root = np.asarray(root, dtype=float)
        cap = max(1, min(int(limit), INITIAL_CAPACITY))
        self.limit = int(limit)
        self.nodes = np.empty((cap, len(root)))
        self.parent = np.full(cap, -1, dtype=np.int64)
        self.nodes[0] = root
        self.n = 1

    def __len__(self) -> int:
        return self.n

    @property
    def full(self) -> bool:
        """The tree holds ``limit`` nodes."""
        return self.n >= self.limit

    def add(self, x: np.ndarray, parent: int) -> int:
        """Append node ``x`` with ``parent``; returns its index."""
        if self.n == len(self.nodes):
            if self.n >= self.limit:
                raise IndexError(f"tree is full ({self.limit} nodes)")
            cap = min(self.limit, 2 * len(self.nodes))
            grown = np.empty((cap, self.nodes.shape[1]))
            grown[:self.n] = self.nodes
            parents = np.full(cap, -1, dtype=np.int64)
            parents[:self.n] = self.parent
            self.nodes, self.parent = grown, parents
        self.nodes[self.n], self.parent[self.n] = x, parent
        self.n += 1
        return self.n - 1

    def path_to(self, leaf: int) -> np.ndarray:
        """The nodes from the root to ``leaf``, ``(k, dim)`` (a copy)."""
        idx = [int(leaf)]
        while self.parent[idx[-1]] >= 0:
            idx.append(int(self.parent[idx[-1]]))
        return self.nodes[idx[::-1]].copy()
