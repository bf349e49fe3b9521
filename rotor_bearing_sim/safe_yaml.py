"""YAML read with limits, for everything that comes from a file or a message (parameters
files, study files, recorded configurations, bag metadata): a document larger than
:data:`MAX_CHARS`, nested deeper than :data:`MAX_DEPTH`, with more than :data:`MAX_ALIASES`
aliases, expanding (aliases followed) to more than :data:`MAX_NODES` nodes, recursive (an alias
inside its own anchor) or with a key given twice in one mapping is a :class:`yaml.YAMLError`
with one line saying which, raised before the document is built: a "billion laughs" or a
1000-deep document neither hangs a reader nor overflows Python's stack."""
from __future__ import annotations

from typing import Any

import yaml
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError
from yaml.nodes import CollectionNode, MappingNode, Node, ScalarNode

#: longest document, characters (the largest configuration written here is about 20 kB)
MAX_CHARS = 4_000_000
#: deepest nesting of collections (a spindle configuration has 6 levels)
MAX_DEPTH = 64
#: most aliases in one document
MAX_ALIASES = 1000
#: most nodes of the document with every alias expanded
MAX_NODES = 1_000_000


class LimitedLoader(yaml.SafeLoader):
    """A SafeLoader that refuses documents beyond the limits (see the module docstring)."""

    def __init__(self, stream):
        text = stream.read() if hasattr(stream, "read") else stream
        if len(text) > MAX_CHARS:
            raise ComposerError(None, None, f"document of {len(text)} characters: at most "
                                f"{MAX_CHARS} are read")
        super().__init__(text)
        self._depth = 0
        self._aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                raise ComposerError(None, None, f"more than {MAX_ALIASES} aliases",
                                    self.peek_event().start_mark)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels",
                                    self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None:
            _check_expansion(node)
        return node

    def construct_mapping(self, node, deep=False):
        if isinstance(node, MappingNode):
            seen: set[str] = set()
            for key, _ in node.value:
                if isinstance(key, ScalarNode) and key.tag != "tag:yaml.org,2002:merge":
                    if key.value in seen:
                        raise ConstructorError(None, None, f"key {key.value!r} given twice",
                                               key.start_mark)
                    seen.add(key.value)
        return super().construct_mapping(node, deep)


def _check_expansion(root: Node) -> None:
    """ComposerError if ``root``, aliases followed, is recursive or has more than
    :data:`MAX_NODES` nodes (counted without expanding: each distinct node once, with the
    size of what it holds)."""
    sizes: dict[int, int] = {}
    stack: list[tuple[Node, bool]] = [(root, False)]
    open_: set[int] = set()
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            open_.discard(key)
            children = _children(node)
            sizes[key] = 1 + sum(sizes[id(c)] for c in children)
            if sizes[key] > MAX_NODES:
                raise ComposerError(None, None, f"more than {MAX_NODES} nodes with its "
                                    "aliases expanded", node.start_mark)
            continue
        if key in sizes:
            continue
        if key in open_:
            raise ComposerError(None, None, "recursive: an alias inside its own anchor",
                                node.start_mark)
        open_.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node))


def _children(node: Node) -> list[Node]:
    if isinstance(node, MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, CollectionNode):
        return list(node.value)
    return []


def load(text: str) -> Any:
    """The document of ``text`` (YAML 1.1, safe tags only) within the limits."""
    return yaml.load(text, Loader=LimitedLoader)  # noqa: S506 - a SafeLoader subclass
