"""Exceptions shared by every subpackage. A leaf module (imports nothing from rfsg), so the section
configs (``rfsg.envs.config`` and the rest) can import it at module level while ``rfsg.config``
imports them; ``from rfsg.config import ConfigError`` keeps working."""


class ConfigError(ValueError):
    """A config file or override names an unknown key or holds a value of the wrong type."""
