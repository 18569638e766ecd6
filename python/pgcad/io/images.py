"""Texture images for the exporters: the bytes and MIME type of a material's texture."""

from __future__ import annotations

from pathlib import Path

from pgcad.errors import FormatError

__all__ = ["texture_image"]

_PNG, _JPEG = b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff"


def texture_image(texture: str | bytes | bytearray) -> tuple[bytes, str]:
    """The bytes and MIME type of a texture (image bytes, or the path of an image file).

    Parameters
    ----------
    texture : bytes or str
        A :class:`pgcad.Material`'s ``texture``.

    Returns
    -------
    data : bytes
    mime : {"image/png", "image/jpeg"}

    Raises
    ------
    FormatError
        If the file cannot be read or is neither PNG nor JPEG (glTF, OBJ and CityJSON
        viewers read only those).

    Examples
    --------
    >>> texture_image(b"\\x89PNG\\r\\n\\x1a\\n...")[1]
    'image/png'
    >>> texture_image(b"GIF89a")
    Traceback (most recent call last):
    ...
    pgcad.errors.FormatError: texture bytes: textures must be PNG or JPEG images
    """
    if isinstance(texture, bytes | bytearray):
        data, where = bytes(texture), "texture bytes"
    else:
        p = Path(texture)
        try:
            data = p.read_bytes()
        except OSError as e:
            raise FormatError(f"cannot read texture {str(p)!r}: {e.strerror}") from e
        where = str(p)
    if data[:8] == _PNG:
        return data, "image/png"
    if data[:3] == _JPEG:
        return data, "image/jpeg"
    raise FormatError(f"{where}: textures must be PNG or JPEG images")
