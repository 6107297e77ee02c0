/* What plan.c shares with merge.c: the plan file and where a job's part lives. */
#ifndef DAYBAKE_SCENE_PLAN_INTERNAL_H
#define DAYBAKE_SCENE_PLAN_INTERNAL_H

#include <stddef.h>
#include "daybake/error.h"
#include "manifest/json_reader.h"

/* DIR/plan.json parsed (an object); DAYBAKE_E_IO when there is none. */
daybake_status plan_load(const char *dir, db_json **out, daybake_error *err);
/* DIR/parts/tIIII_fAAAA-BBBB (tiled) or DIR/parts/fAAAA-BBBB. */
void plan_part_folder(char *dst, size_t size, const char *dir, int tile, int tiles, int first, int last);

#endif
