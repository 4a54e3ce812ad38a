/**
 * @file params.c
 * @brief The parameter table (see params.h), expanded from FSW_PARAMS (param_table.h): each row
 *        names a double of fsw_config_t with its stable id, unit and range.
 */
#include "fsw/params.h"

#include "fsw/param_table.h"

#include <math.h>
#include <string.h>

/* Designated by id: a duplicated id is a compile error (-Woverride-init), a missing one an empty
 * row that test_params finds. */
#if defined(FSW_PARAM_NAMES_OFF_BOARD)
#define FSW_PARAM_TEXT_(s) ""
#else
#define FSW_PARAM_TEXT_(s) s
#endif
#define FSW_PARAM_ROW_(id, name, field, def, unit, min, max, source) \
    [(id)] = {FSW_PARAM_TEXT_(name), FSW_PARAM_TEXT_(unit), offsetof(fsw_config_t, field), (min), (max), (def)},
static const fsw_param_info_t PARAMS[] = {FSW_PARAMS(FSW_PARAM_ROW_)};

#define PARAM_COUNT ((uint16_t)(sizeof PARAMS / sizeof PARAMS[0]))

uint16_t fsw_param_count(void)
{
    return PARAM_COUNT;
}

const fsw_param_info_t *fsw_param_info(uint16_t id)
{
    return (id < PARAM_COUNT) ? &PARAMS[id] : NULL;
}

bool fsw_param_find(const char *name, uint16_t *id)
{
    if ((name == NULL) || (id == NULL) || (FSW_PARAM_NAME_LEN < 2u)) {
        return false; /* FSW_PARAM_NAMES_OFF_BOARD: no names on board */
    }
    for (uint16_t i = 0u; i < PARAM_COUNT; ++i) {
        if (strncmp(PARAMS[i].name, name, FSW_PARAM_NAME_LEN) == 0) {
            *id = i;
            return true;
        }
    }
    return false;
}

fsw_param_status_t fsw_param_get(const fsw_config_t *cfg, uint16_t id, double *value)
{
    if ((cfg == NULL) || (value == NULL) || (id >= PARAM_COUNT)) {
        return FSW_PARAM_BAD_ID;
    }
    double v;
    (void)memcpy(&v, (const unsigned char *)cfg + PARAMS[id].offset, sizeof v);
    *value = v;
    return FSW_PARAM_OK;
}

fsw_param_status_t fsw_param_set(fsw_config_t *cfg, uint16_t id, double value)
{
    if ((cfg == NULL) || (id >= PARAM_COUNT)) {
        return FSW_PARAM_BAD_ID;
    }
    if (!isfinite(value)) {
        return FSW_PARAM_NOT_FINITE;
    }
    if ((value < PARAMS[id].min) || (value > PARAMS[id].max)) {
        return FSW_PARAM_OUT_OF_RANGE;
    }
    (void)memcpy((unsigned char *)cfg + PARAMS[id].offset, &value, sizeof value);
    return FSW_PARAM_OK;
}

const char *fsw_param_status_name(fsw_param_status_t s)
{
    switch (s) {
    case FSW_PARAM_OK:
        return "ok";
    case FSW_PARAM_BAD_ID:
        return "no such parameter";
    case FSW_PARAM_NOT_FINITE:
        return "value not finite";
    case FSW_PARAM_OUT_OF_RANGE:
        return "value outside the parameter's range";
    default:
        return "unknown status";
    }
}
