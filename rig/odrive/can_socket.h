/* A CAN_RAW socket bound to one interface, shared by the rig and the demo controller. */
#ifndef WMR_RIG_CAN_SOCKET_H
#define WMR_RIG_CAN_SOCKET_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Opens a CAN_RAW socket on iface. Returns the descriptor, or -1 with a one-line message
   ("--can IFACE: ...") naming the failing step (no CAN support, no such interface, bind). */
int wmr_can_socket_open(const char *iface, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
