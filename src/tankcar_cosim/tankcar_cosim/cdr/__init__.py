"""The CDR layer: message layouts parsed from the ``.msg`` definitions
(:mod:`~tankcar_cosim.cdr.layout`) and the encoders and decoders generated from them
(:mod:`~tankcar_cosim.cdr.codec`). No ROS import.

Every CDR codec of the tree derives from it: the lockstep's control messages
(:mod:`tankcar_cosim.control_cdr`), the data records (:mod:`tankcar_cosim.record_cdr`), the
bag's padding normalization, the analysis's column reading. A change to a ``.msg`` file
reaches all of them through the installed definition, with no hand edit.
"""

from tankcar_cosim.cdr.codec import (
    HEADER,
    CdrCodec,
    CdrDecodingError,
    CdrEncodingError,
    codec,
    zero_padding,
)
from tankcar_cosim.cdr.layout import (
    FieldLayout,
    MessageLayout,
    UnknownMessageTypeError,
    installed_layouts,
    msg_text,
    parse_msg,
    schema_layouts,
)

__all__ = [
    "HEADER",
    "CdrCodec",
    "CdrDecodingError",
    "CdrEncodingError",
    "FieldLayout",
    "MessageLayout",
    "UnknownMessageTypeError",
    "codec",
    "installed_layouts",
    "msg_text",
    "parse_msg",
    "schema_layouts",
    "zero_padding",
]
