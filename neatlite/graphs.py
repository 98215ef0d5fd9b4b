"""Graph algorithms on a genome's connection list: reachability, cycles, layering.

A network's graph is given as an iterable of ``(in_node, out_node)`` pairs (the keys of the
*enabled* connection genes when a phenotype is built; all keys when a mutation checks for a
cycle). Input nodes are the negative keys ``-1..-n`` and never have incoming edges that matter.

These questions are answered here, each by one function:

* :func:`required_for_output`: which nodes can influence an output (the others are dead
  weight and are left out of the phenotype);
* :func:`creates_cycle`: would adding one more connection close a loop (forbidden in a
  feed-forward genome); :func:`find_cycle` and :func:`has_cycle`: is there a loop already
  (the feed-forward invariant that ``Genome.validate`` checks);
* :func:`feed_forward_layers`: an evaluation order, as layers of nodes whose inputs are all
  computed by earlier layers.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence

Edge = tuple[int, int]


class GraphCycleError(ValueError):
    """The required part of a network contains a cycle, so it cannot be evaluated feed-forward."""


def required_for_output(
    inputs: Iterable[int], outputs: Iterable[int], connections: Iterable[Edge]
) -> set[int]:
    """Return the non-input nodes on some path that ends at an output.

    The outputs themselves are always included (even unconnected ones); input nodes never
    are. A hidden node from which no output can be reached is "dangling": it does not change
    any output, so the phenotype skips it.

    Args:
        inputs: the input node keys.
        outputs: the output node keys.
        connections: ``(in_node, out_node)`` pairs, usually the enabled connections.

    Returns:
        The set of output and hidden node keys that an output depends on.

    Implements: the pruning of unexpressed structure when a NEAT genotype is mapped to its
    phenotype (Stanley & Miikkulainen 2002, sec. 3.1, Fig. 2: only expressed genes act).
    """
    input_set = set(inputs)
    sources_of: dict[int, list[int]] = defaultdict(list)
    for a, b in connections:
        sources_of[b].append(a)
    required = set(outputs)
    frontier = list(required)
    while frontier:
        node = frontier.pop()
        for source in sources_of.get(node, ()):
            if source not in input_set and source not in required:
                required.add(source)
                frontier.append(source)
    return required


def creates_cycle(connections: Iterable[Edge], test: Edge) -> bool:
    """Tell whether adding the connection ``test`` to ``connections`` would close a cycle.

    Assumes ``connections`` itself is acyclic. Adding ``a -> b`` closes a cycle exactly when
    ``a == b`` or ``a`` is already reachable from ``b``.

    Args:
        connections: the existing ``(in_node, out_node)`` pairs.
        test: the candidate ``(in_node, out_node)``.

    Returns:
        True if the candidate would make the graph cyclic.

    Implements: the feed-forward constraint on the add-connection mutation (Stanley &
    Miikkulainen 2002, sec. 3.1), checked by a depth-first search.
    """
    start, goal = test[1], test[0]
    if start == goal:
        return True
    targets_of: dict[int, list[int]] = defaultdict(list)
    for a, b in connections:
        targets_of[a].append(b)
    seen = {start}
    stack = [start]
    while stack:
        node = stack.pop()
        for target in targets_of.get(node, ()):
            if target == goal:
                return True
            if target not in seen:
                seen.add(target)
                stack.append(target)
    return False


def find_cycle(connections: Iterable[Edge]) -> list[int] | None:
    """The nodes of one cycle of the directed graph, in path order, or ``None`` if it has none.

    Args:
        connections: ``(in_node, out_node)`` pairs (a genome's ``connections`` dict works: its
            keys are the pairs); self-loops count as cycles.

    Implements: the feed-forward invariant of a genome (no recurrent loop, Stanley &
    Miikkulainen 2002, sec. 3.1), by an iterative depth-first search.
    """
    targets_of: dict[int, list[int]] = defaultdict(list)
    for a, b in connections:
        targets_of[a].append(b)
    state: dict[int, int] = {}  # 1 = on the DFS stack, 2 = finished
    for root in list(targets_of):
        if state.get(root):
            continue
        stack = [(root, iter(targets_of[root]))]
        state[root] = 1
        while stack:
            node, successors = stack[-1]
            target = next(successors, None)
            if target is None:
                state[node] = 2
                stack.pop()
            elif state.get(target) == 1:
                path = [n for n, _ in stack]
                return path[path.index(target) :]
            elif not state.get(target):
                state[target] = 1
                stack.append((target, iter(targets_of.get(target, ()))))
    return None


def has_cycle(connections: Iterable[Edge]) -> bool:
    """Whether the directed graph of ``(in_node, out_node)`` pairs has a cycle (see
    :func:`find_cycle`).

    Implements: the feed-forward invariant of a genome (no recurrent loop).
    """
    return find_cycle(connections) is not None


def node_depths(
    inputs: Iterable[int], outputs: Iterable[int], sources_of: Mapping[int, Sequence[int]]
) -> dict[int, int]:
    """The layer of every node an output depends on: its longest path from the inputs.

    A node fed only by inputs, or by nothing, is at depth 0; any other node is one deeper
    than its deepest non-input source. Found by one depth-first search backwards from the
    outputs, which visits exactly the required nodes (see :func:`required_for_output`).

    Args:
        inputs: the input node keys.
        outputs: the output node keys.
        sources_of: for each node, the keys of the nodes feeding it (expressed connections).

    Returns:
        node key -> depth, for the outputs and every node on a path to one.

    Raises:
        GraphCycleError: if the required nodes contain a cycle (it is named).

    Implements: a topological order by depth-first search (Tarjan 1976), grouped by
    longest-path depth: the layered form in which a feed-forward NEAT network is activated.
    """
    input_set = set(inputs)
    depth: dict[int, int] = {}
    for root in outputs:
        if root in depth:
            continue
        path = [root]  # the nodes whose sources are being explored, deepest last
        pending = [iter(sources_of.get(root, ()))]
        while path:
            for source in pending[-1]:
                if source in input_set or source in depth:
                    continue
                if source in path:
                    cycle = path[path.index(source) :]
                    raise GraphCycleError(
                        f"the network is not feed-forward: nodes {sorted(cycle)} form a cycle; "
                        "a feed-forward genome must have an acyclic graph of enabled connections"
                    )
                path.append(source)
                pending.append(iter(sources_of.get(source, ())))
                break
            else:
                node = path.pop()
                pending.pop()
                below = [depth[s] for s in sources_of.get(node, ()) if s not in input_set]
                depth[node] = max(below) + 1 if below else 0
    return depth


def feed_forward_layers(
    inputs: Iterable[int], outputs: Iterable[int], connections: Iterable[Edge]
) -> list[list[int]]:
    """Split the required nodes into layers that can be evaluated one after another.

    Layer ``d`` holds the nodes of depth ``d`` (see :func:`node_depths`): the first layer has
    the nodes fed only by inputs and the nodes with no incoming connection at all (they output
    ``activation(bias)``). Nodes that no output depends on are left out. Each layer is sorted
    by node key, so the order is deterministic.

    Args:
        inputs: the input node keys.
        outputs: the output node keys.
        connections: ``(in_node, out_node)`` pairs of the expressed (enabled) connections.

    Returns:
        A list of layers, each a sorted list of node keys; every node's sources lie in earlier
        layers or among the inputs.

    Raises:
        GraphCycleError: if the required nodes contain a cycle.

    Implements: the layered evaluation order of a feed-forward NEAT network.
    """
    sources_of: dict[int, list[int]] = defaultdict(list)
    for a, b in connections:
        sources_of[b].append(a)
    depth = node_depths(inputs, outputs, sources_of)
    layers: list[list[int]] = [[] for _ in range(max(depth.values(), default=-1) + 1)]
    for node in sorted(depth):
        layers[depth[node]].append(node)
    return layers
