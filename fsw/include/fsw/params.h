/**
 * @file params.h
 * @brief Parameter table of the flight software: every tunable number of fsw_config_t by a stable
 *        name and id, with its unit and plausible range (cFS table services / PX4 parameters style).
 *
 * Used for parameter uploads over LCM (by id, fixed-size message) and by the harness's
 * `--fsw-set name=value`. Setting a parameter only checks its own range; the caller validates the
 * whole configuration with fsw_config_validate() (and fsw_init()) afterwards.
 * The rows come from FSW_PARAMS (fsw/param_table.h): id, name, field, default with its source,
 * unit and range, once. Ids are the table index; they never change meaning within a release
 * (append new rows at the end; the changes of issue 11 are listed in param_table.h).
 */
#ifndef FSW_PARAMS_H
#define FSW_PARAMS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "fsw/fsw.h"

/* FSW_PARAM_NAMES_OFF_BOARD (the Cortex-M4F images, mk/reliability.mk): the names and units stay on the
 * ground, in param_table.h and the host tools, as cFS keeps table definitions; the flight image uploads
 * and checks by id only (-5.3 KB of .rodata). fsw_param_find() then finds nothing. */
#if defined(FSW_PARAM_NAMES_OFF_BOARD)
#define FSW_PARAM_NAME_LEN 1u
#define FSW_PARAM_UNIT_LEN 1u
#else
#define FSW_PARAM_NAME_LEN 40u /**< name buffer, NUL included (arrays, not pointers: the table is pure .rodata) */
#define FSW_PARAM_UNIT_LEN 12u
#endif

typedef struct {
    char name[FSW_PARAM_NAME_LEN]; /**< stable dotted name, e.g. "coarse_law.speed_limit_mps" */
    char unit[FSW_PARAM_UNIT_LEN]; /**< SI unit ("-" for dimensionless) */
    size_t offset;     /**< byte offset of the double inside fsw_config_t */
    double min;        /**< smallest accepted value */
    double max;        /**< largest accepted value */
    double default_value; /**< the value of fsw_config_default() */
} fsw_param_info_t;

typedef enum {
    FSW_PARAM_OK = 0,
    FSW_PARAM_BAD_ID = 1,      /**< no such id / name */
    FSW_PARAM_NOT_FINITE = 2,  /**< NaN or infinite value */
    FSW_PARAM_OUT_OF_RANGE = 3 /**< outside [min, max] of the table */
} fsw_param_status_t;

/** Number of parameters in the table. */
uint16_t fsw_param_count(void);
/** Row `id`, or NULL when id >= fsw_param_count(). */
const fsw_param_info_t *fsw_param_info(uint16_t id);
/** Id of `name` (NUL-terminated; at most FSW_PARAM_NAME_LEN characters compared); false when not found. */
bool fsw_param_find(const char *name, uint16_t *id);
/** Read parameter `id` of `cfg` into `*value`. */
fsw_param_status_t fsw_param_get(const fsw_config_t *cfg, uint16_t id, double *value);
/** Set parameter `id` of `cfg` to `value` after checking it is finite and inside the row's range;
 *  `cfg` is unchanged on error. */
fsw_param_status_t fsw_param_set(fsw_config_t *cfg, uint16_t id, double value);
/** Short text of a status. */
const char *fsw_param_status_name(fsw_param_status_t s);

#endif /* FSW_PARAMS_H */
