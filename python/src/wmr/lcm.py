"""The rig's LCM messages (lcmtypes/*.lcm and lcmtypes/old/*.lcm): lcm-gen's Python bindings,
generated when the package is built (setup.py), as wmr.lcm.command_t, state_t, contact_t,
rig_status_t and the earlier state_v1_t. Their fingerprints are the C rig's, so
`state_t.decode(data)` reads what wmr-rig publishes and `command_t().encode()` is what it takes.
Publishing needs the lcm package (pip install "wmr[lcm]"); the types themselves do not.

COMMAND, STATE, STATUS: the channels under wmr-rig's default prefix WMR_ (docs/rig.md).
"""
from ._lcmtypes import wmr as _types

COMMAND, STATE, STATUS = "WMR_COMMAND", "WMR_STATE", "WMR_STATUS"

# every type lcm-gen wrote, whatever lcmtypes/ holds
TYPES = {k: v for k, v in vars(_types).items() if k.endswith("_t") and isinstance(v, type)}
globals().update(TYPES)
__all__ = ["COMMAND", "STATE", "STATUS", "TYPES", *TYPES]
