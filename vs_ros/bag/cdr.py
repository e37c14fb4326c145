"""
Header stamp of a serialized (CDR) message without deserialising it.

Every vs_ros message type except plain ``Twist`` starts with a
``std_msgs/Header`` whose first field is ``builtin_interfaces/Time``
(``int32 sec``, ``uint32 nanosec``).  In a CDR payload they follow the
4-byte encapsulation header, which also says the byte order — so the stamp
of an image is two integers at a fixed offset, and neither the recorder nor
the reader has to copy the pixels to get it.
"""

from __future__ import annotations

import struct

#: encapsulation identifiers (first two bytes): plain CDR and XCDR2, big / little endian
_BIG = {b'\x00\x00', b'\x00\x06', b'\x00\x10'}
_LITTLE = {b'\x00\x01', b'\x00\x07', b'\x00\x11'}


def header_stamp_ns(data: bytes | memoryview) -> int:
    """
    Nanoseconds of the leading ``header.stamp`` of a CDR payload.

    Only meaningful for types whose first field is a ``std_msgs/Header``.
    Raises :class:`ValueError` for payloads too short or with an unknown
    encapsulation.
    """
    raw = bytes(data[:12])
    if len(raw) < 12:
        raise ValueError(f'CDR payload of {len(raw)} bytes is too short for a header stamp')
    enc = raw[:2]
    if enc in _LITTLE:
        sec, nsec = struct.unpack_from('<iI', raw, 4)
    elif enc in _BIG:
        sec, nsec = struct.unpack_from('>iI', raw, 4)
    else:
        raise ValueError(f'unknown CDR encapsulation {enc.hex()}')
    return sec * 1_000_000_000 + nsec
