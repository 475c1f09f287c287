#define _DEFAULT_SOURCE /* struct ifreq, SIOCGIFINDEX */
#include "can_socket.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

int wmr_can_socket_open(const char *iface, char *err, size_t errlen) {
  struct ifreq ifr;
  memset(&ifr, 0, sizeof ifr);
  if (strlen(iface) >= sizeof ifr.ifr_name) {
    snprintf(err, errlen, "--can %s: interface name too long", iface);
    return -1;
  }
  int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    snprintf(err, errlen, "--can %s: socket(PF_CAN): %s (does this kernel have CAN support?)", iface, strerror(errno));
    return -1;
  }
  strcpy(ifr.ifr_name, iface);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    snprintf(err, errlen, "--can %s: no such interface: %s", iface, strerror(errno));
    close(fd);
    return -1;
  }
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
    snprintf(err, errlen, "--can %s: bind: %s", iface, strerror(errno));
    close(fd);
    return -1;
  }
  return fd;
}
