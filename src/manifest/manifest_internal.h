/* The manifest stage's shared insides: the verify report's fields, opaque in the public API
 * (daybake/encode.h), for verify.c and its tests. */
#ifndef DAYBAKE_MANIFEST_INTERNAL_H
#define DAYBAKE_MANIFEST_INTERNAL_H

#include "daybake/encode.h"

struct daybake_verify_report {
  int frames;                /* frames listed */
  int mismatched;            /* frames whose file decodes to another checksum */
  int missing;               /* frames whose file is missing or unreadable */
  char bad[4096];            /* comma-separated "index:file" of mismatched/missing frames */
  /* The same frames one per line, "INDEX FILE: checksum differs" or "INDEX FILE: missing or
   * unreadable (REASON)", for people; cut with a last line "..." when it does not fit. */
  char details[16384];
  int checked;               /* frames that have a file and a checksum (the others are not decoded) */
  int complete;              /* the manifest's "complete": 1 true, 0 false or absent */
};

#endif
