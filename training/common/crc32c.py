"""CRC32C (Castagnoli), the CRC of the wire protocol and of the model file (FORMAT.md section 4).

Reflected polynomial 0x82F63B78, init 0xFFFFFFFF, xorout 0xFFFFFFFF. Check value: crc32c(b"123456789")
is 0xE3069283.
"""

_POLY = 0x82F63B78


def _make_table() -> list[int]:
    table = []
    for b in range(256):
        crc = b
        for _ in range(8):
            crc = (crc >> 1) ^ (_POLY if crc & 1 else 0)
        table.append(crc)
    return table


_TABLE = _make_table()


def crc32c(data: bytes, crc: int = 0) -> int:
    """CRC32C of `data`; pass a previous result as `crc` to continue over concatenated chunks."""
    c = crc ^ 0xFFFFFFFF
    table = _TABLE
    for byte in data:
        c = (c >> 8) ^ table[(c ^ byte) & 0xFF]
    return c ^ 0xFFFFFFFF
