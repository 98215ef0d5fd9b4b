"""Historical markings: innovation numbers and new node ids, handed out by the Population.

Stanley & Miikkulainen (2002), sec. 3.2: every new connection gene gets the next global
innovation number, and "by keeping a list of the innovations that occurred in the current
generation, it is possible to ensure that when the same structure arises more than once through
independent mutations in the same generation, each identical mutation is assigned the same
innovation number". Here that list is kept for both structural mutations:

* adding the connection ``(in, out)``: the same pair gets the same innovation number;
* splitting the connection ``(in, out)`` with a new node: the same new node id and the same two
  innovation numbers for ``(in, new)`` and ``(new, out)``.

The lists are cleared by ``start_generation``; the counters never go back. An innovation number
therefore always refers to one ``(in, out)`` pair, while one pair may get several numbers over a
run (if it is added again in a later generation), exactly as in the paper.

The tracker belongs to the Population (run state), never to the config.
"""

from __future__ import annotations

from neatlite import records


class InnovationTracker:
    """Hands out innovation numbers and node ids, reusing them within one generation.

    Args:
        next_innovation: the first innovation number to give out.
        next_node_id: the first new (hidden) node id to give out.

    Implements: Stanley & Miikkulainen (2002), sec. 3.2 (historical markings, per-generation
    innovation list).
    """

    def __init__(self, next_innovation: int = 0, next_node_id: int = 0) -> None:
        self.next_innovation = next_innovation
        self.next_node_id = next_node_id
        self._connections: dict[tuple[int, int], int] = {}
        self._splits: dict[tuple[int, int], int] = {}

    def start_generation(self) -> None:
        """Forget this generation's innovations; the counters keep counting."""
        self._connections.clear()
        self._splits.clear()

    def connection_innovation(self, in_node: int, out_node: int) -> int:
        """The innovation number of a new connection ``(in_node, out_node)``."""
        key = (in_node, out_node)
        number = self._connections.get(key)
        if number is None:
            number = self._connections[key] = self.next_innovation
            self.next_innovation += 1
        return number

    def split_innovation(self, in_node: int, out_node: int) -> tuple[int, int, int]:
        """The new node id and the innovation numbers for splitting ``(in_node, out_node)``.

        Returns:
            ``(node_id, innovation of (in_node, node_id), innovation of (node_id, out_node))``.
        """
        key = (in_node, out_node)
        node_id = self._splits.get(key)
        if node_id is None:
            node_id = self._splits[key] = self.next_node_id
            self.next_node_id += 1
        return (
            node_id,
            self.connection_innovation(in_node, node_id),
            self.connection_innovation(node_id, out_node),
        )

    def to_dict(self) -> dict:
        """Plain-data state, for checkpoints."""
        return {
            "next_innovation": self.next_innovation,
            "next_node_id": self.next_node_id,
            "connections": [[i, o, n] for (i, o), n in self._connections.items()],
            "splits": [[i, o, n] for (i, o), n in self._splits.items()],
        }

    @classmethod
    def from_dict(cls, data: dict, where: str = "tracker") -> InnovationTracker:
        """Rebuild a tracker from ``to_dict()`` output.

        Raises:
            RecordError: a field is missing or has the wrong type (named by ``where``).
        """
        tracker = cls(
            records.integer(data, "next_innovation", where, low=0),
            records.integer(data, "next_node_id", where, low=0),
        )
        tracker._connections = _triples(data, "connections", where)
        tracker._splits = _triples(data, "splits", where)
        return tracker


def _triples(data: dict, name: str, where: str) -> dict[tuple[int, int], int]:
    """The ``[in, out, number]`` lists of one of the tracker's two tables."""
    table = {}
    for index, entry in enumerate(records.items(data, name, where)):
        in_node, out_node, number = records.int_list(entry, f"{where}.{name}[{index}]", 3)
        table[(in_node, out_node)] = number
    return table
