/* What $info reports: firmware version, protocol version, build stamp. */
#ifndef EXO_LINK_INFO_H
#define EXO_LINK_INFO_H

#include "link/messages.h"

#ifndef EXO_FW_VERSION
#define EXO_FW_VERSION "0.1.0"
#endif

#define LINK_STR_(x) #x
#define LINK_STR(x) LINK_STR_(x)
#define LINK_FW_VERSION EXO_FW_VERSION
#define LINK_PROTOCOL_STRING LINK_STR(LINK_PROTOCOL_VERSION)
#define LINK_BUILD __DATE__ " " __TIME__
/* First line after a reset; pc_bridge recognises a reset by it. */
#define LINK_BANNER "exo-digit " LINK_FW_VERSION " [link " LINK_PROTOCOL_STRING ", '$' for help]"

#endif /* EXO_LINK_INFO_H */
