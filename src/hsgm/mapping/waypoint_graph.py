"""The global waypoint graph G of the decision map (paper Sec. 3.2), updated incrementally.

World frame z-up, metres. One floor-tagged graph for all floors: `update(layer)`
takes the `GeometricLayer` of one floor.

Nodes. The floor's navigable voxels are grouped in cubic cells of
`node_voxel_m`; a cell with too few voxels (`min_cell_fill`) is noise and makes no
node. The node is the navigable voxel nearest (xy) to the cell's centroid, so it
lies on observed floor. It is kept if no obstacle voxel centre lies in the closed
cylinder of radius `agent_radius_m` spanning [z - cylinder_below_m, z +
agent_height_m]; near stairs (paper isValid, `stair_exempt`) only obstacle voxels
`stair_step_m` above z count (see `cylinder_index.cylinders_blocked`).

Edges. Nodes i, j are joined when |p_i - p_j| <= max_edge_m, |dz| <= max_edge_dz_m
and every interior sample of the segment (every `edge_sample_m`, heights
interpolated) is (a) supported: a navigable voxel within `support_radius_m` in xy and
`support_dz_m` in height, and (b) clear: no obstacle voxel within `edge_clearance_m`
in xy in [z - cylinder_below_m, z + agent_height_m], with the same stair rule
(see `cylinder_index.segments_clear`). Nodes of one floor are tested against that
floor's latest layer; nodes of two floors (where at least one is a stair node: the
staircase is where floors meet) against both floors' latest layers (support in
either, obstacles in neither).
Edge cost is the 3D Euclidean length.

Incremental update. Only cells within reach of the layer's `dirty_points` are
recomputed, and only node pairs touching a changed node or passing within the
check radii of a dirty point are re-tested; the result equals a full rebuild as long
as every class change since the previous update of that floor is in `dirty_points`.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from hsgm.errors import ConfigError
from hsgm.mapping.cylinder_index import (
    FloorIndex,
    cell_keys,
    cell_representatives,
    crop_layer,
    cylinders_blocked,
    pairs_between,
    segments_clear,
)
from hsgm.mapping.decision_config import GraphConfig
from hsgm.mapping.layers import GeometricLayer
from hsgm.types import FloatArray

if TYPE_CHECKING:
    import networkx


@dataclass(frozen=True)
class GraphUpdate:
    """What one `WaypointGraph.update` did (counts, for logs and benchmarks)."""

    floor_index: int
    full: bool
    nodes_added: int
    nodes_removed: int
    nodes_moved: int
    pairs_checked: int
    n_nodes: int
    n_edges: int


class WaypointGraph:
    """Floor-tagged waypoint graph: node arrays plus adjacency dicts (id -> {id: cost})."""

    def __init__(self, config: GraphConfig | None = None) -> None:
        self.config = config or GraphConfig()
        self._n = 0  # node ids allocated so far (ids are never reused for another cell)
        self._pos_store = np.zeros((0, 3))
        self._floor_store = np.zeros(0, dtype=np.int64)
        self._stair_store = np.zeros(0, dtype=bool)
        self._alive_store = np.zeros(0, dtype=bool)
        self._key_store = np.zeros(0, dtype=np.int64)
        self._adj: list[dict[int, float]] = []
        self._cell_node: dict[int, int] = {}
        self._layers: dict[int, GeometricLayer] = {}  # latest layer per floor
        self._indexes: dict[int, FloorIndex] = {}  # full-layer indexes, built on request
        self._labels: np.ndarray | None = None
        self._tree: cKDTree | None = None
        self._pos_list: list[list[float]] | None = None
        self.version = 0  # incremented by every update that changes a node or an edge

    @classmethod
    def from_edges(
        cls,
        positions: FloatArray,
        edges: Sequence[tuple[int, int]],
        floors: Sequence[int] | None = None,
        config: GraphConfig | None = None,
    ) -> WaypointGraph:
        """A hand-made graph (node i at positions[i], Euclidean edge costs), for tests and
        tools; a later `update` of one of its floors rebuilds that floor from the layer."""
        pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        g = cls(config)
        fl = [0] * len(pos) if floors is None else list(floors)
        for i, p in enumerate(pos):
            g._add_node(-(i + 1), p, fl[i], False)  # negative keys: no map cell
        for i, j in edges:
            if not (0 <= i < len(pos) and 0 <= j < len(pos)) or i == j:
                raise ConfigError(f"WaypointGraph.from_edges: bad edge ({i}, {j}) for {len(pos)} nodes.")
            w = float(np.linalg.norm(pos[i] - pos[j]))
            g._adj[i][j] = w
            g._adj[j][i] = w
        return g

    # ------------------------------------------------- node arrays (views, by id)
    @property
    def _pos(self) -> FloatArray:
        return self._pos_store[: self._n]

    @property
    def _floor(self) -> np.ndarray:
        return self._floor_store[: self._n]

    @property
    def _stair(self) -> np.ndarray:
        return self._stair_store[: self._n]

    @property
    def _alive(self) -> np.ndarray:
        return self._alive_store[: self._n]

    @property
    def _key(self) -> np.ndarray:
        return self._key_store[: self._n]

    # ---------------------------------------------------------------- queries
    @property
    def n_nodes(self) -> int:
        return int(self._alive.sum())

    @property
    def n_edges(self) -> int:
        return sum(len(a) for a in self._adj) // 2

    @property
    def positions(self) -> FloatArray:
        """(capacity, 3) node positions indexed by node id; read only, see `alive`."""
        return self._pos

    @property
    def alive(self) -> np.ndarray:
        """(capacity,) bool: which node ids exist now (removed ids may come back)."""
        return self._alive

    @property
    def adjacency(self) -> Sequence[Mapping[int, float]]:
        """adjacency[i] maps each neighbour id of node i to the edge cost (m); read only."""
        return self._adj

    def position_list(self) -> list[list[float]]:
        """Node positions as Python lists (by id), cached between updates, for Python loops."""
        if self._pos_list is None:
            self._pos_list = self._pos.tolist()
        return self._pos_list

    def node_ids(self) -> np.ndarray:
        return np.flatnonzero(self._alive)

    def position(self, node: int) -> FloatArray:
        return self._pos[node].copy()

    def floor_of(self, node: int) -> int:
        return int(self._floor[node])

    def is_stair(self, node: int) -> bool:
        return bool(self._stair[node])

    def neighbors(self, node: int) -> Mapping[int, float]:
        return self._adj[node]

    def has_edge(self, i: int, j: int) -> bool:
        return j in self._adj[i]

    def edges(self) -> np.ndarray:
        """(E, 2) node id pairs, i < j."""
        rows, cols = self._adjacency_coo()
        keep = rows < cols
        return np.stack([rows[keep], cols[keep]], axis=1)

    def floor_index(self, floor: int) -> FloorIndex | None:
        """The cylinder indexes of the latest layer of `floor` (None if never seen)."""
        if floor not in self._indexes and floor in self._layers:
            self._indexes[floor] = FloorIndex.build(self._layers[floor])
        return self._indexes.get(floor)

    def nearest_node(self, xyz: FloatArray, max_distance: float = np.inf, component: int | None = None) -> int | None:
        """Id of the node nearest to `xyz` (3D), optionally within one component; None if none."""
        ids = self.node_ids()
        if len(ids) == 0:
            return None
        p = np.asarray(xyz, dtype=np.float64).reshape(3)
        if component is not None:
            ids = ids[self.components()[ids] == component]
            if len(ids) == 0:
                return None
            d = np.linalg.norm(self._pos[ids] - p, axis=1)
            best = int(np.argmin(d))
            return int(ids[best]) if d[best] <= max_distance else None
        d, k = self._node_tree().query(p, distance_upper_bound=max_distance)
        return int(ids[k]) if np.isfinite(d) else None

    def nearest_nodes(self, xyz: FloatArray, max_distance: float = np.inf) -> np.ndarray:
        """Nearest node id of each query point (N, 3); -1 where none within max_distance."""
        q = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
        ids = self.node_ids()
        if len(ids) == 0 or len(q) == 0:
            return np.full(len(q), -1, dtype=np.int64)
        d, k = self._node_tree().query(q, distance_upper_bound=max_distance)
        ok = np.isfinite(d)
        out = np.full(len(q), -1, dtype=np.int64)
        out[ok] = ids[k[ok]]
        return out

    def components(self) -> np.ndarray:
        """Connected-component label per node id (capacity,); -1 for removed ids."""
        if self._labels is None:
            n = len(self._alive)
            rows, cols = self._adjacency_coo()
            mat = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n)).tocsr()
            _, labels = connected_components(mat, directed=False)
            labels = labels.astype(np.int64)
            labels[~self._alive] = -1
            self._labels = labels
        return self._labels

    def segment_is_free(self, a: FloatArray, b: FloatArray, floor: int) -> bool:
        """Would the straight segment a -> b pass the edge test on `floor`'s latest layer?"""
        index = self.floor_index(floor)
        if index is None:
            return False
        p = np.asarray(a, dtype=np.float64).reshape(1, 3)
        q = np.asarray(b, dtype=np.float64).reshape(1, 3)
        return bool(segments_clear(p, q, index, self.config)[0])

    def nodes_within(self, xyz: FloatArray, radius_m: float) -> np.ndarray:
        """Ids of the nodes within `radius_m` (3D) of `xyz`, nearest first."""
        ids = self.node_ids()
        if len(ids) == 0:
            return ids
        p = np.asarray(xyz, dtype=np.float64).reshape(3)
        k = np.asarray(self._node_tree().query_ball_point(p, radius_m), dtype=np.int64)
        found = ids[k]
        return found[np.argsort(np.linalg.norm(self._pos[found] - p, axis=1), kind="stable")]

    def legs_free(self, origin: FloatArray, nodes: np.ndarray, clearance_m: float) -> np.ndarray:
        """Does the straight leg origin (3,) -> each node pass the edge test on the node's floor,
        with `clearance_m` instead of `edge_clearance_m`? bool (N,); False on a floor never seen."""
        nodes = np.asarray(nodes, dtype=np.int64)
        free = np.zeros(len(nodes), dtype=bool)
        cfg = replace(self.config, edge_clearance_m=clearance_m)
        p = np.asarray(origin, dtype=np.float64).reshape(1, 3)
        floors = self._floor[nodes]
        for f in np.unique(floors):
            layer = self._layers.get(int(f))
            if layer is None:
                continue
            k = np.flatnonzero(floors == f)
            ends = self._pos[nodes[k]]
            reach = float(np.max(np.linalg.norm(ends[:, :2] - p[0, :2], axis=1)))
            reach += max(clearance_m, cfg.support_radius_m) + layer.voxel_size
            index = FloorIndex.build(crop_layer(layer, p[:, :2], reach))  # the legs' surroundings only
            free[k] = segments_clear(np.repeat(p, len(k), axis=0), ends, index, cfg)
        return free

    def to_networkx(self) -> networkx.Graph:
        """A networkx copy for debugging and plots (not for the hot path)."""
        import networkx as nx

        g = nx.Graph()
        for i in self.node_ids():
            g.add_node(
                int(i),
                pos=self._pos[i].copy(),
                floor=int(self._floor[i]),
                stair=bool(self._stair[i]),
            )
        for i, j in self.edges():
            g.add_edge(int(i), int(j), weight=self._adj[int(i)][int(j)])
        return g

    def _node_tree(self) -> cKDTree:
        if self._tree is None:
            self._tree = cKDTree(self._pos[self._alive])
        return self._tree

    def _adjacency_coo(self) -> tuple[np.ndarray, np.ndarray]:
        lens = np.fromiter((len(a) for a in self._adj), dtype=np.int64, count=len(self._adj))
        rows = np.repeat(np.arange(len(self._adj)), lens)
        cols = np.fromiter(itertools.chain.from_iterable(self._adj), dtype=np.int64, count=int(lens.sum()))
        return rows, cols

    # ---------------------------------------------------------------- updates
    def update(self, layer: GeometricLayer) -> GraphUpdate:
        """Bring the nodes and edges of `layer`'s floor up to date with it.

        The first layer of a floor is a full build; later ones recompute only around
        `layer.dirty_points` (voxels whose class changed since the previous layer).
        """
        self._check_layer(layer)
        floor = layer.floor_index
        first = floor not in self._layers
        self._layers[floor] = layer
        self._indexes.pop(floor, None)
        if first:
            index = FloorIndex.build(layer)
            self._indexes[floor] = index
            return self._apply(layer, index, cells=None, dirty_xy=None)
        dirty = np.asarray(layer.dirty_points, dtype=np.float64).reshape(-1, 3)
        if len(dirty) == 0:
            return GraphUpdate(floor, False, 0, 0, 0, 0, self.n_nodes, self.n_edges)
        index = FloorIndex.build(crop_layer(layer, dirty[:, :2], self._query_reach()))
        return self._apply(
            layer,
            index,
            cells=self._affected_cells(dirty, layer),
            dirty_xy=np.unique(dirty[:, :2], axis=0),
        )

    def rebuild(self, layer: GeometricLayer) -> GraphUpdate:
        """Drop `layer`'s floor and build it from scratch (ignores dirty_points)."""
        self._check_layer(layer)
        self._drop_floor(layer.floor_index)
        return self.update(layer)

    def _check_layer(self, layer: GeometricLayer) -> None:
        if not layer.voxel_size > 0.0:
            raise ConfigError(
                f"GeometricLayer of floor {layer.floor_index} has voxel_size "
                f"{layer.voxel_size!r}: the geometric map must give a positive voxel size."
            )
        for name in ("nav_points", "obstacle_points", "stair_points", "dirty_points"):
            arr = np.asarray(getattr(layer, name))
            if arr.size and (arr.ndim != 2 or arr.shape[1] != 3):
                raise ConfigError(
                    f"GeometricLayer.{name} of floor {layer.floor_index} has shape "
                    f"{arr.shape}: expected (N, 3) world points."
                )

    def _drop_floor(self, floor: int) -> None:
        self.version += 1
        for i in np.flatnonzero(self._alive & (self._floor == floor)):
            self._remove_node(int(i))
        self._indexes.pop(floor, None)
        self._layers.pop(floor, None)
        self._invalidate()

    def _invalidate(self) -> None:
        self._labels = None
        self._tree = None
        self._pos_list = None

    def _query_reach(self) -> float:
        """Largest xy distance from a dirty voxel to a map point an incremental update reads."""
        cfg = self.config
        radius = max(cfg.agent_radius_m, cfg.edge_clearance_m, cfg.support_radius_m)
        m = int(np.ceil(cfg.agent_radius_m / cfg.node_voxel_m))
        node_reach = (m + 1) * cfg.node_voxel_m * np.sqrt(2.0)
        return max(node_reach, radius) + cfg.max_edge_m + radius + 0.05

    def _affected_cells(self, dirty: FloatArray, layer: GeometricLayer) -> np.ndarray:
        """Keys of every node cell whose node can change when the columns at `dirty` change.

        Dirty points are taken as whole xy columns: every cell within the agent radius in
        xy, at any height between the floor's lowest and highest node or nav voxel.
        """
        cfg = self.config
        c = cfg.node_voxel_m
        floor = layer.floor_index
        z = [np.asarray(layer.nav_points, dtype=np.float64).reshape(-1, 3)[:, 2], dirty[:, 2]]
        z.append(self._pos[self._alive & (self._floor == floor), 2])
        zs = np.concatenate(z)
        iz = np.arange(int(np.floor(zs.min() / c)) - 1, int(np.floor(zs.max() / c)) + 2)
        base = np.unique(np.floor(dirty[:, :2] / c).astype(np.int64), axis=0)
        m = int(np.ceil(cfg.agent_radius_m / c))
        ring = np.arange(-m, m + 1)
        off = np.stack(np.meshgrid(ring, ring, indexing="ij"), -1).reshape(-1, 2)
        xy = np.unique((base[:, None, :] + off[None, :, :]).reshape(-1, 2), axis=0)
        cells = np.column_stack([np.repeat(xy, len(iz), axis=0), np.tile(iz, len(xy))])
        centers = ((cells + 0.5) * c).astype(np.float64)
        return np.unique(cell_keys(centers, c, floor))

    def _apply(
        self,
        layer: GeometricLayer,
        index: FloorIndex,
        cells: np.ndarray | None,
        dirty_xy: FloatArray | None,
    ) -> GraphUpdate:
        floor = layer.floor_index
        new_keys, new_pos, new_stair = self._compute_nodes(layer, index, cells)
        old = np.flatnonzero(self._alive & (self._floor == floor))
        if cells is not None:
            old = old[np.isin(self._key[old], cells)]
        new_set = dict(zip(new_keys.tolist(), range(len(new_keys)), strict=True))
        changed: list[int] = []
        removed = moved = 0
        for i in old.tolist():
            if int(self._key[i]) not in new_set:
                self._remove_node(i)
                changed.append(i)
                removed += 1
        added = 0
        for k, r in new_set.items():
            known = self._cell_node.get(k)
            if known is not None and self._alive[known]:
                i = known
                if np.array_equal(self._pos[i], new_pos[r]) and self._stair[i] == new_stair[r]:
                    continue
                self._pos[i], self._stair[i] = new_pos[r], new_stair[r]
                moved += 1
                for j in list(self._adj[i]):
                    del self._adj[j][i]
                self._adj[i].clear()
            else:
                i = self._add_node(k, new_pos[r], floor, bool(new_stair[r]))
                added += 1
            changed.append(i)
        prev = self._labels if removed == 0 and moved == 0 else None
        self._invalidate()
        checked, added_edges, edge_removed = self._update_edges(
            floor, index, np.asarray(changed, dtype=np.int64), dirty_xy
        )
        self._invalidate()
        self._merge_labels(None if edge_removed else prev, added_edges)
        if changed or len(added_edges) or edge_removed:
            self.version += 1
        return GraphUpdate(floor, cells is None, added, removed, moved, checked, self.n_nodes, self.n_edges)

    def _compute_nodes(
        self, layer: GeometricLayer, index: FloorIndex, cells: np.ndarray | None
    ) -> tuple[np.ndarray, FloatArray, np.ndarray]:
        cfg = self.config
        nav = np.asarray(layer.nav_points, dtype=np.float64).reshape(-1, 3)
        keys = cell_keys(nav, cfg.node_voxel_m, layer.floor_index)
        if cells is not None:
            sel = np.isin(keys, cells)
            nav, keys = nav[sel], keys[sel]
        min_count = max(1, int(np.ceil(cfg.min_cell_fill * (cfg.node_voxel_m / layer.voxel_size) ** 2)))
        cell_ids, reps = cell_representatives(nav, keys, min_count)
        r, below, h = cfg.agent_radius_m, cfg.cylinder_below_m, cfg.agent_height_m
        valid = ~cylinders_blocked(index, reps, r, cfg)
        stair = index.stairs.any_in_cylinders(reps, r, below, h)
        return cell_ids[valid], reps[valid], stair[valid]

    def _add_node(self, key: int, pos: FloatArray, floor: int, stair: bool) -> int:
        i = self._cell_node.get(key)
        if i is None:
            i = self._n
            if i >= len(self._pos_store):
                self._grow(max(64, 2 * len(self._pos_store)))
            self._n += 1
            self._adj.append({})
            self._cell_node[key] = i
        self._pos_store[i], self._floor_store[i] = pos, floor
        self._stair_store[i], self._key_store[i] = stair, key
        self._alive_store[i] = True
        return i

    def _grow(self, capacity: int) -> None:
        def grown(a: np.ndarray) -> np.ndarray:
            out = np.zeros((capacity, *a.shape[1:]), dtype=a.dtype)
            out[: len(a)] = a
            return out

        self._pos_store = grown(self._pos_store)
        self._floor_store = grown(self._floor_store)
        self._stair_store = grown(self._stair_store)
        self._key_store = grown(self._key_store)
        self._alive_store = grown(self._alive_store)

    def _remove_node(self, i: int) -> None:
        for j in self._adj[i]:
            del self._adj[j][i]
        self._adj[i].clear()
        self._alive[i] = False

    def _update_edges(
        self, floor: int, index: FloorIndex, changed: np.ndarray, dirty_xy: FloatArray | None
    ) -> tuple[int, np.ndarray, bool]:
        """Re-test every node pair whose edge can have changed.

        Returns (pairs tested, (A, 2) edges added, whether any edge was removed).
        """
        pairs = self._candidate_pairs(floor, changed, dirty_xy)
        if len(pairs) == 0:
            return 0, pairs, False
        valid = self._pairs_valid(pairs, floor, index)
        d = np.linalg.norm(self._pos[pairs[:, 0]] - self._pos[pairs[:, 1]], axis=1)
        adj = self._adj
        added = np.zeros(len(pairs), dtype=bool)
        removed = False
        for k, ((i, j), ok, w) in enumerate(zip(pairs.tolist(), valid.tolist(), d.tolist(), strict=True)):
            if ok:
                added[k] = j not in adj[i]
                adj[i][j] = w
                adj[j][i] = w
            elif j in adj[i]:
                del adj[i][j]
                del adj[j][i]
                removed = True
        return len(pairs), pairs[added], removed

    def _merge_labels(self, prev: np.ndarray | None, added: np.ndarray) -> None:
        """Component labels after edges were only added (new nodes start alone); else recompute."""
        if prev is None:
            self._labels = None
            return
        n = len(self._alive)
        labels = np.full(n, -1, dtype=np.int64)
        labels[: len(prev)] = prev
        fresh = np.flatnonzero(self._alive & (labels < 0))
        top = int(labels.max(initial=-1)) + 1
        labels[fresh] = top + np.arange(len(fresh))
        if len(added):
            m = top + len(fresh)
            a, b = labels[added[:, 0]], labels[added[:, 1]]
            link = coo_matrix((np.ones(len(a)), (a, b)), shape=(m, m))
            _, merged = connected_components(link, directed=False)
            labels = np.where(labels >= 0, merged[np.maximum(labels, 0)], -1)
        self._labels = labels

    def _candidate_pairs(self, floor: int, changed: np.ndarray, dirty_xy: FloatArray | None) -> np.ndarray:
        """Alive pairs (i < j) within max_edge_m and max_edge_dz_m that need a re-test."""
        cfg = self.config
        ids = self.node_ids()
        if len(ids) < 2:
            return np.zeros((0, 2), dtype=np.int64)
        tree = self._node_tree()
        if dirty_xy is None:
            mine = ids[self._floor[ids] == floor]
            pairs = pairs_between(self._pos[mine], mine, tree, ids, cfg.max_edge_m)
        else:
            live = changed[self._alive[changed]]
            p1 = pairs_between(self._pos[live], live, tree, ids, cfg.max_edge_m)
            p2 = self._pairs_near_dirty(floor, ids, dirty_xy)
            pairs = np.concatenate([p1, p2])
        if len(pairs) == 0:
            return pairs
        pairs = np.unique(np.sort(pairs, axis=1), axis=0)
        pairs = pairs[pairs[:, 0] != pairs[:, 1]]
        dz = np.abs(self._pos[pairs[:, 0], 2] - self._pos[pairs[:, 1], 2])
        return pairs[dz <= cfg.max_edge_dz_m]

    def _pairs_near_dirty(self, floor: int, ids: np.ndarray, dirty_xy: FloatArray) -> np.ndarray:
        """Pairs with an endpoint on `floor` whose segment passes within the check radii of a
        dirty voxel (xy)."""
        cfg = self.config
        rr = max(cfg.edge_clearance_m, cfg.support_radius_m) + 1e-6
        dtree = cKDTree(dirty_xy)
        d, _ = dtree.query(self._pos[ids, :2], distance_upper_bound=cfg.max_edge_m + rr)
        near = ids[np.isfinite(d)]
        if len(near) < 2:
            return np.zeros((0, 2), dtype=np.int64)
        ntree = cKDTree(self._pos[near])
        m = ntree.sparse_distance_matrix(ntree, cfg.max_edge_m, output_type="ndarray")
        pairs = np.stack([near[m["i"]], near[m["j"]]], axis=1)
        pairs = pairs[
            (pairs[:, 0] < pairs[:, 1]) & ((self._floor[pairs[:, 0]] == floor) | (self._floor[pairs[:, 1]] == floor))
        ]
        a, b = self._pos[pairs[:, 0], :2], self._pos[pairs[:, 1], :2]
        half = 0.5 * np.linalg.norm(b - a, axis=1)
        dm, _ = dtree.query(0.5 * (a + b))
        return pairs[dm <= half + rr]

    def _pairs_valid(self, pairs: np.ndarray, floor: int, index: FloorIndex) -> np.ndarray:
        """Edge test of each candidate pair: on one floor against `index`; across floors (at
        least one stair endpoint) against the latest layers of both floors."""
        i, j = pairs[:, 0], pairs[:, 1]
        fi, fj = self._floor[i], self._floor[j]
        valid = np.zeros(len(pairs), dtype=bool)
        same = np.flatnonzero((fi == floor) & (fj == floor))
        if len(same):
            valid[same] = segments_clear(self._pos[i[same]], self._pos[j[same]], index, self.config)
        cross = np.flatnonzero((fi != fj) & (self._stair[i] | self._stair[j]))
        for other in np.unique(np.where(fi[cross] == floor, fj[cross], fi[cross])):
            k = cross[(fi[cross] == other) | (fj[cross] == other)]
            other_index = self.floor_index(int(other))
            if other_index is not None:
                both = [index, other_index]
                valid[k] = segments_clear(self._pos[i[k]], self._pos[j[k]], both, self.config)
        return valid
