"""Encoding ACL messages as bytes: the versioned JSON wire format and the FIPA string.

Both codecs are pure functions of the message and round-trip exactly:
``loads(dumps(m, format=f), format=f) == m`` for every message ``m``.

``"json"`` (the wire default) is a UTF-8 JSON object ``{"v": 1, ...}`` holding
only the parameters that are set. AIDs travel as ``"name@platform"`` strings,
``reply_by`` as ISO 8601 with its UTC offset. Text content travels in
``"content"``; **bytes content travels base64-encoded in ``"content_b64"``**, so
the type (str or bytes) survives the trip. A decoder refuses a version it does
not know, unknown keys and ill-typed values.

``"fipa"`` is the FIPA ACL string representation (FIPA SC00070I) as JADE prints
it: ``(request :sender (agent-identifier :name a@p) :receiver (set
(agent-identifier :name b@p)) :content "..." :conversation-id c1)``. Values are
FIPA words when they can be, otherwise quoted strings with ``\\"`` and ``\\\\``
escapes. **Bytes content is a FIPA byte-length-encoded string** ``#5"hello``:
the raw bytes follow the quote, so the output is bytes, not text.
``reply_by`` is a FIPA date-time ``YYYYMMDDTHHMMSSmmmZ`` in UTC (six fraction
digits when the time has sub-millisecond precision). User parameters print as
``:X-key "value"``. The parser also reads JADE's upper-case performatives and the
``:addresses`` / ``:resolvers`` of an agent-identifier (which it ignores).

Decoding bytes from the wire never raises anything but
:class:`~agentrt.acl.ACLDecodeError`, which names the field, what was expected
and what was found.
"""

from __future__ import annotations

import base64
import binascii
import functools
import json
from collections.abc import Callable, Mapping
from datetime import UTC, datetime
from types import MappingProxyType
from typing import Literal

from agentrt.acl._exceptions import ACLDecodeError
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage, trusted_message
from agentrt.acl.performative import Performative

__all__ = ["JSON_VERSION", "Format", "dumps", "loads"]

Format = Literal["json", "fipa"]
"""The codec names :func:`dumps` and :func:`loads` accept."""

JSON_VERSION = 1
"""The version number the JSON codec writes in ``"v"`` and requires when reading."""

# (message attribute, JSON key, FIPA parameter) for the optional string fields.
_TEXT_FIELDS: tuple[tuple[str, str], ...] = (
    ("reply_with", "reply-with"),
    ("in_reply_to", "in-reply-to"),
    ("language", "language"),
    ("encoding", "encoding"),
    ("ontology", "ontology"),
    ("protocol", "protocol"),
    ("conversation_id", "conversation-id"),
)
_FIPA_TO_ATTR = {fipa: attr for attr, fipa in _TEXT_FIELDS}


def dumps(msg: ACLMessage, format: Format = "json") -> bytes:
    """Encode ``msg`` in ``format`` (``"json"`` or ``"fipa"``).

    Raises:
        ValueError: for an unknown format.
    """
    if format == "json":
        return _json_dumps(msg)
    if format == "fipa":
        return _fipa_dumps(msg)
    raise ValueError(f"format: expected 'json' or 'fipa', got {format!r}")


def loads(data: bytes, format: Format = "json") -> ACLMessage:
    """Decode one message from ``data`` in ``format``.

    Raises:
        ACLDecodeError: when ``data`` is not a valid message in that format.
        ValueError: for an unknown format.
    """
    if format != "json" and format != "fipa":
        raise ValueError(f"format: expected 'json' or 'fipa', got {format!r}")
    if type(data) is not bytes:
        if not isinstance(data, bytes | bytearray | memoryview):
            raise ACLDecodeError(format, "message", "bytes", type(data).__name__)
        data = bytes(data)
    try:
        if format == "json":
            return _json_loads(data)
        return _FipaParser(data).message()
    except RecursionError:
        raise ACLDecodeError(format, "message", "nesting of reasonable depth", "too deep") from None
    except ACLDecodeError:
        raise
    except (ValueError, TypeError) as exc:  # a value the message constructor refused
        raise ACLDecodeError(format, "message", "a valid message", str(exc)) from None


# --------------------------------------------------------------------------- JSON
#
# The JSON codec is the hot path of cross-process messaging, so it avoids work
# that does not change its result. The writer joins the object by hand (the
# json module still escapes every string), giving the bytes json.dumps would.
# The reader scans with one shared decoder, looks performatives up in a table,
# memoises AID parsing and builds the message positionally. Every check is
# made in the documented order with the same error; bytes the fast path cannot
# read go through ``json.loads`` itself, so what is accepted and how a refusal
# is worded are exactly the standard library's.

_ENCODE = json.JSONEncoder(ensure_ascii=False, separators=(",", ":")).encode
_quote: Callable[[str], str] = json.encoder.encode_basestring  # as ensure_ascii=False escapes
_TEXT_ATTRS: tuple[str, ...] = tuple(attr for attr, _ in _TEXT_FIELDS)
_TEXT_KEYS = frozenset(_TEXT_ATTRS)
_NO_PARAMS: Mapping[str, str] = ACLMessage(Performative.INFORM).user_params
# The decoder's own scanner (set in JSONDecoder.__init__; typeshed omits it).
_SCAN: Callable[[str, int], tuple[object, int]] = json.JSONDecoder().scan_once  # type: ignore[attr-defined]
_JSON_HEAD = f'{{"v":{JSON_VERSION},"performative":"'
_PERFORMATIVES: dict[str, Performative] = {p.value: p for p in Performative}
_AID_CACHE_SIZE = 4096


@functools.lru_cache(maxsize=_AID_CACHE_SIZE)
def _parse_aid(text: str) -> AID:
    """``AID.parse`` memoised: AIDs are immutable values, so sharing them is safe.

    A name that does not parse raises ``ValueError`` every time (errors are not
    cached). The cache is bounded, so untrusted names cannot grow memory.
    """
    return AID.parse(text)


def _json_dumps(msg: ACLMessage) -> bytes:
    # Built by hand in the key order and with the separators json.dumps(obj,
    # ensure_ascii=False, separators=(",", ":")) would use, so the bytes are
    # the same; every string goes through the json module's own escaping.
    out = [_JSON_HEAD, msg.performative.value, '"']
    if msg.sender is not None:
        out += (',"sender":', _quote(str(msg.sender)))
    out.append(',"receivers":')
    out.append(_quote_list(msg.receivers))
    if msg.reply_to:
        out += (',"reply_to":', _quote_list(msg.reply_to))
    content = msg.content
    if isinstance(content, str):
        out += (',"content":', _quote(content))
    elif content is not None:
        out += (',"content_b64":"', base64.b64encode(content).decode("ascii"), '"')
    for attr, _ in _TEXT_FIELDS:
        value = getattr(msg, attr)
        if value is not None:
            out += (',"', attr, '":', _quote(value))
    if msg.reply_by is not None:
        out += (',"reply_by":', _quote(msg.reply_by.isoformat()))
    if msg.user_params:
        out += (',"user_params":', _ENCODE(dict(msg.user_params)))
    out.append("}")
    return "".join(out).encode("utf-8")


def _quote_list(aids: tuple[AID, ...]) -> str:
    if len(aids) == 1:
        return "[" + _quote(str(aids[0])) + "]"
    return "[" + ",".join([_quote(str(a)) for a in aids]) + "]"


_JSON_KEYS = frozenset(
    {"v", "performative", "sender", "receivers", "reply_to", "content", "content_b64"}
    | {attr for attr, _ in _TEXT_FIELDS}
    | {"reply_by", "user_params"}
)


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _json_error(field: str, expected: str, got: object) -> ACLDecodeError:
    return ACLDecodeError("json", field, expected, _short(got))


def _json_aid(field: str, value: object) -> AID:
    if type(value) is not str:
        raise _json_error(field, "an agent name 'name@platform'", value)
    try:
        return _parse_aid(value)
    except ValueError:
        raise _json_error(field, "an agent name 'name@platform'", value) from None


def _json_aids(field: str, value: object) -> tuple[AID, ...]:
    if type(value) is not list:
        raise _json_error(field, "a list of agent names", value)
    if len(value) == 1:  # the common case: one receiver
        return (_json_aid(f"{field}[0]", value[0]),)
    return tuple(_json_aid(f"{field}[{i}]", item) for i, item in enumerate(value))


def _json_object(data: bytes) -> object:
    """The JSON value in ``data``; ``json.loads`` semantics and errors, UTF-8 first.

    The fast path scans UTF-8 text that is exactly one JSON value (what
    :func:`dumps` writes); anything else (surrounding whitespace, another
    encoding, a BOM, an error) is left to ``json.loads``, which decides.
    """
    try:
        text = data.decode("utf-8")
        value, end = _SCAN(text, 0)
        if end == len(text):
            return value
    except (UnicodeDecodeError, StopIteration, ValueError, RecursionError):
        pass  # let json.loads decide and word the error
    try:
        return json.loads(data)
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise _json_error("message", "a UTF-8 JSON object", f"{data[:40]!r} ({exc})") from None


def _json_loads(data: bytes) -> ACLMessage:
    obj = _json_object(data)
    if type(obj) is not dict:
        raise _json_error("message", "a JSON object", obj)
    get = obj.get
    version = get("v")
    if version != JSON_VERSION:
        raise _json_error("v", f"version {JSON_VERSION}", version)
    if not _JSON_KEYS.issuperset(obj):
        unknown = sorted(set(obj) - _JSON_KEYS)
        raise _json_error(unknown[0], "a known parameter", unknown[0])
    name = get("performative")
    performative = _PERFORMATIVES.get(name) if type(name) is str else None
    if performative is None:
        try:
            performative = Performative(str(name))
        except ValueError:
            raise _json_error("performative", "a FIPA performative", name) from None
    sender = _json_aid("sender", obj["sender"]) if "sender" in obj else None
    receivers = _json_aids("receivers", get("receivers", []))
    reply_to = _json_aids("reply_to", obj["reply_to"]) if "reply_to" in obj else ()
    content: str | bytes | None = get("content")
    if content is not None or "content" in obj:
        if "content_b64" in obj:
            raise _json_error("content_b64", "only one of content and content_b64", "both")
        if type(content) is not str:
            raise _json_error("content", "a string", content)
    elif "content_b64" in obj:
        content = _json_b64(obj["content_b64"])
    reply_with = get("reply_with")
    in_reply_to = get("in_reply_to")
    language = get("language")
    encoding = get("encoding")
    ontology = get("ontology")
    protocol = get("protocol")
    conversation_id = get("conversation_id")
    if _TEXT_KEYS.intersection(obj):  # each one given must be a string
        for attr in _TEXT_ATTRS:
            if attr in obj and type(obj[attr]) is not str:
                raise _json_error(attr, "a string", obj[attr])
    reply_by = _json_datetime(obj["reply_by"]) if "reply_by" in obj else None
    params = _json_params(obj["user_params"]) if "user_params" in obj else _NO_PARAMS
    return trusted_message(
        performative,
        sender,
        receivers,
        reply_to,
        content,
        language,
        encoding,
        ontology,
        protocol,
        conversation_id,
        reply_with,
        in_reply_to,
        reply_by,
        params,
    )


def _json_b64(raw: object) -> bytes:
    if type(raw) is not str:
        raise _json_error("content_b64", "a base64 string", raw)
    try:
        return base64.b64decode(raw, validate=True)
    except (binascii.Error, ValueError):
        raise _json_error("content_b64", "a base64 string", raw) from None


def _json_params(params: object) -> Mapping[str, str]:
    if type(params) is not dict or not all(
        type(k) is str and type(v) is str for k, v in params.items()
    ):
        raise _json_error("user_params", "an object of strings", params)
    return MappingProxyType(params)


def _json_datetime(value: object) -> datetime:
    if isinstance(value, str):
        try:
            parsed = datetime.fromisoformat(value)
        except ValueError:
            parsed = None
        if parsed is not None and parsed.utcoffset() is not None:
            return parsed
    raise _json_error("reply_by", "an ISO 8601 date-time with UTC offset", value)


# --------------------------------------------------------------------------- FIPA

_WORD_BAD_FIRST = frozenset(b'#-@:"()0123456789')
_WORD_BAD = frozenset(b'"() \t\r\n\x0b\x0c')
_DELIMS = frozenset(b'()"' + bytes(range(0x21)))


def _is_word(text: str) -> bool:
    raw = text.encode("utf-8")
    if not raw or raw[0] in _WORD_BAD_FIRST:
        return False
    return all(b > 0x20 and b not in _WORD_BAD for b in raw)


def _fipa_text(text: str) -> bytes:
    if _is_word(text):
        return text.encode("utf-8")
    escaped = text.replace("\\", "\\\\").replace('"', '\\"')
    return b'"' + escaped.encode("utf-8") + b'"'


def _fipa_aid(aid: AID) -> bytes:
    return b"(agent-identifier :name " + _fipa_text(str(aid)) + b")"


def _fipa_aid_set(aids: tuple[AID, ...]) -> bytes:
    return b"(set" + b"".join(b" " + _fipa_aid(a) for a in aids) + b")"


def _fipa_datetime(when: datetime) -> bytes:
    utc = when.astimezone(UTC)
    stamp = utc.strftime("%Y%m%dT%H%M%S")
    micros = utc.microsecond
    frac = f"{micros // 1000:03d}" if micros % 1000 == 0 else f"{micros:06d}"
    return f"{stamp}{frac}Z".encode("ascii")


def _fipa_dumps(msg: ACLMessage) -> bytes:
    parts: list[bytes] = [b"(" + msg.performative.value.encode("ascii")]
    if msg.sender is not None:
        parts.append(b":sender " + _fipa_aid(msg.sender))
    parts.append(b":receiver " + _fipa_aid_set(msg.receivers))
    if msg.reply_to:
        parts.append(b":reply-to " + _fipa_aid_set(msg.reply_to))
    content = msg.content
    if isinstance(content, str):
        parts.append(b":content " + _fipa_text(content))
    elif content is not None:
        parts.append(b":content #" + str(len(content)).encode("ascii") + b'"' + content)
    for attr, name in _TEXT_FIELDS:
        value = getattr(msg, attr)
        if value is not None:
            parts.append(b":" + name.encode("ascii") + b" " + _fipa_text(value))
    if msg.reply_by is not None:
        parts.append(b":reply-by " + _fipa_datetime(msg.reply_by))
    for key, value in msg.user_params.items():
        if not _is_word(key) or key[:2].lower() == "x-":
            raise ValueError(f"user_params: expected a FIPA word as key, got {key!r}")
        parts.append(b":X-" + key.encode("utf-8") + b" " + _fipa_text(value))
    return b" ".join(parts) + b")"


class _FipaParser:
    """A recursive-descent parser over the bytes of one FIPA ACL message."""

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.pos = 0

    def error(self, field: str, expected: str) -> ACLDecodeError:
        snippet = self.data[self.pos : self.pos + 20]
        got = "end of input" if not snippet else repr(snippet)
        return ACLDecodeError("fipa", field, expected, got, self.pos)

    def skip_ws(self) -> None:
        data, pos = self.data, self.pos
        while pos < len(data) and data[pos] in b" \t\r\n\x0b\x0c":
            pos += 1
        self.pos = pos

    def peek(self) -> int | None:
        self.skip_ws()
        return self.data[self.pos] if self.pos < len(self.data) else None

    def expect(self, char: bytes, field: str) -> None:
        if self.peek() != char[0]:
            raise self.error(field, repr(char.decode()))
        self.pos += 1

    def word(self, field: str) -> str:
        self.skip_ws()
        start = pos = self.pos
        data = self.data
        while pos < len(data) and data[pos] not in _DELIMS:
            pos += 1
        if pos == start:
            raise self.error(field, "a word")
        self.pos = pos
        return self.text(data[start:pos], field, start)

    def text(self, raw: bytes, field: str, start: int) -> str:
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            self.pos = start
            raise self.error(field, "UTF-8 text") from None

    def string(self, field: str) -> str:
        """A quoted string literal (the opening quote is at ``self.pos``)."""
        data = self.data
        start = self.pos
        pos = start + 1
        out = bytearray()
        while True:
            end = pos
            while end < len(data) and data[end] not in b'"\\':
                end += 1
            out += data[pos:end]
            if end >= len(data):
                self.pos = start
                raise self.error(field, "a closing '\"'")
            if data[end] == 0x22:  # closing quote
                self.pos = end + 1
                return self.text(bytes(out), field, start)
            if end + 1 >= len(data):
                self.pos = end
                raise self.error(field, "an escaped character")
            out.append(data[end + 1])
            pos = end + 2

    def byte_string(self, field: str) -> bytes:
        """A byte-length-encoded string ``#N"...`` (the ``#`` is at ``self.pos``)."""
        data = self.data
        pos = self.pos + 1
        start = pos
        while pos < len(data) and 0x30 <= data[pos] <= 0x39:
            pos += 1
        if pos == start or pos >= len(data) or data[pos] != 0x22:
            raise self.error(field, 'a byte-length-encoded string #N"...')
        length = int(data[start:pos])
        body_start = pos + 1
        if body_start + length > len(data):
            self.pos = body_start
            raise self.error(field, f"{length} bytes of content")
        self.pos = body_start + length
        return data[body_start : self.pos]

    def value(self, field: str) -> str:
        char = self.peek()
        if char == 0x22:
            return self.string(field)
        if char is None or char in b"()#":
            raise self.error(field, "a word or a quoted string")
        return self.word(field)

    def aid(self, field: str) -> AID:
        self.expect(b"(", field)
        if self.word(field).lower() != "agent-identifier":
            raise self.error(field, "(agent-identifier ...)")
        name: str | None = None
        while self.peek() != 0x29:
            if self.peek() != 0x3A:
                raise self.error(field, "':name', ':addresses', ':resolvers' or ')'")
            self.pos += 1
            key = self.word(field).lower()
            if key == "name":
                at = self.pos
                name = self.value(f"{field} :name")
                try:
                    parsed = AID.parse(name)
                except ValueError:
                    self.pos = at
                    raise self.error(f"{field} :name", "an agent name 'name@platform'") from None
            elif key in ("addresses", "resolvers"):
                self.skip_expression(f"{field} :{key}")
            else:
                raise self.error(field, "':name', ':addresses', ':resolvers' or ')'")
        self.pos += 1
        if name is None:
            raise self.error(field, "an agent-identifier with :name")
        return parsed

    def skip_expression(self, field: str) -> None:
        char = self.peek()
        if char == 0x28:
            self.pos += 1
            while self.peek() != 0x29:
                if self.peek() is None:
                    raise self.error(field, "')'")
                self.skip_expression(field)
            self.pos += 1
        else:
            self.value(field)

    def aid_set(self, field: str) -> tuple[AID, ...]:
        self.expect(b"(", field)
        if self.word(field).lower() not in ("set", "sequence"):
            raise self.error(field, "(set ...)")
        aids: list[AID] = []
        while self.peek() != 0x29:
            if self.peek() is None:
                raise self.error(field, "')'")
            aids.append(self.aid(field))
        self.pos += 1
        return tuple(aids)

    def datetime(self, field: str) -> datetime:
        at = self.pos
        text = self.value(field)
        for fmt_len, fmt in ((19, "%Y%m%dT%H%M%S%fZ"), (22, "%Y%m%dT%H%M%S%fZ")):
            if len(text) == fmt_len:
                try:
                    return datetime.strptime(text, fmt).replace(tzinfo=UTC)
                except ValueError:
                    break
        self.pos = at
        raise self.error(field, "a FIPA date-time YYYYMMDDTHHMMSSmmmZ")

    def message(self) -> ACLMessage:
        self.expect(b"(", "message")
        at = self.pos
        name = self.word("performative")
        try:
            performative = Performative(name.lower())
        except ValueError:
            self.pos = at
            raise self.error("performative", "a FIPA performative") from None
        fields: dict[str, object] = {"performative": performative}
        params: dict[str, str] = {}
        seen: set[str] = set()
        while True:
            char = self.peek()
            if char == 0x29:
                self.pos += 1
                break
            if char != 0x3A:
                raise self.error("message", "a ':parameter' or ')'")
            self.pos += 1
            at = self.pos
            key = self.word("parameter")
            lower = key.lower()
            # FIPA parameter names are case-insensitive; user parameter names
            # (after the X- prefix) keep their case, so X-r and X-R are distinct.
            ident = "x-" + key[2:] if lower.startswith("x-") else lower
            if ident in seen:
                self.pos = at
                raise self.error(key, "each parameter at most once")
            seen.add(ident)
            parse = self._PARAMS.get(lower)
            if parse is not None:
                attr, value = parse(self, lower)
                fields[attr] = value
            elif lower.startswith("x-") and len(key) > 2:
                params[key[2:]] = self.value(key)
            else:
                self.pos = at
                raise self.error("parameter", "a FIPA message parameter")
        if self.peek() is not None:
            raise self.error("message", "end of input after ')'")
        if params:
            fields["user_params"] = params
        return ACLMessage(**fields)  # type: ignore[arg-type]

    def _sender(self, key: str) -> tuple[str, object]:
        return "sender", self.aid(key)

    def _receiver(self, key: str) -> tuple[str, object]:
        return "receivers", self.aid_set(key)

    def _reply_to(self, key: str) -> tuple[str, object]:
        return "reply_to", self.aid_set(key)

    def _content(self, key: str) -> tuple[str, object]:
        if self.peek() == 0x23:
            return "content", self.byte_string(key)
        return "content", self.value(key)

    def _reply_by(self, key: str) -> tuple[str, object]:
        return "reply_by", self.datetime(key)

    def _text_field(self, key: str) -> tuple[str, object]:
        return _FIPA_TO_ATTR[key], self.value(key)

    _PARAMS: dict[str, Callable[[_FipaParser, str], tuple[str, object]]] = {
        "sender": _sender,
        "receiver": _receiver,
        "reply-to": _reply_to,
        "content": _content,
        "reply-by": _reply_by,
        **dict.fromkeys(_FIPA_TO_ATTR, _text_field),
    }
