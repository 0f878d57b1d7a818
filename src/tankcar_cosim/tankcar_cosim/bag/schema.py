"""Message definitions as rosbag2 stores them in an MCAP bag (schema encoding ``ros2msg``).

rosbag2 (Jazzy) writes, for a type ``pkg/msg/Type``, the text of its ``.msg``
file, then for every type it depends on (recursively, each once) a line of 80
``=``, a line ``MSG: pkg/Type`` and that type's ``.msg`` text. Readers such as
``rosbags`` and ``mcap_ros2`` parse exactly this format to decode CDR.

Definitions and type hashes are read from the installed ``share/<pkg>/msg``
directories (``.msg`` and the ``.json`` type description with its RIHS01 hash),
found through the ament resource index (:mod:`tankcar_cosim.cdr.layout`, whose parser
also gives the dependencies), so this works for any installed message package, ours or a
user's, and needs no ROS runtime.
"""

from __future__ import annotations

import functools
import json

from tankcar_cosim.cdr.layout import (
    SCHEMA_SEPARATOR,
    UnknownMessageTypeError,
    canonical_type_name,
    installed_file,
    installed_layouts,
    msg_text,
    split_type_name,
)

__all__ = ["SEPARATOR", "UnknownMessageTypeError", "message_definition", "msg_text", "type_hash"]

SEPARATOR = SCHEMA_SEPARATOR


@functools.cache
def message_definition(type_name: str) -> str:
    """The full ``ros2msg`` schema text of a type, as rosbag2 writes it: the root's text,
    then each type it depends on, breadth first, each once."""
    root = canonical_type_name(type_name)
    text = msg_text(root)
    for dependency in installed_layouts(root):
        if dependency == root:
            continue
        package, name = split_type_name(dependency)
        if not text.endswith("\n"):
            text += "\n"
        text += f"{SEPARATOR}\nMSG: {package}/{name}\n{msg_text(dependency)}"
    return text


@functools.cache
def type_hash(type_name: str) -> str:
    """The RIHS01 type hash of a type (as in the installed type description)."""
    root = canonical_type_name(type_name)
    description = json.loads(installed_file(type_name, ".json").read_text())
    for entry in description.get("type_hashes", []):
        if entry.get("type_name") == root:
            return entry["hash_string"]
    raise UnknownMessageTypeError(f"no RIHS01 hash for '{root}' in its type description")
