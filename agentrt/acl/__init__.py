"""FIPA-ACL: performatives, agent identifiers, messages, codecs and templates.

Everything here is a pure value or a pure function: no event loop, no I/O.
"""

from agentrt.acl._exceptions import ACLDecodeError
from agentrt.acl.aid import AID
from agentrt.acl.codec import JSON_VERSION, Format, dumps, loads
from agentrt.acl.message import ACLMessage, Content
from agentrt.acl.performative import Performative
from agentrt.acl.template import MessageTemplate

__all__ = [
    "AID",
    "ACLDecodeError",
    "ACLMessage",
    "Content",
    "Format",
    "JSON_VERSION",
    "MessageTemplate",
    "Performative",
    "dumps",
    "loads",
]
