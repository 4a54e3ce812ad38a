/**
 * @file telemetry_pack.h
 * @brief The flight software's output messages packed from fsw_output_t, once, for every process that
 *        publishes them: the flight app (fsw_app.c) and the processor-in-the-loop bridge
 *        (tools/pil/bridge.c), so that FSW_HK and FSW_IMAGE_REQUEST mean the same over SIL and PIL.
 *
 * Pure packing: no LCM calls, no I/O. What differs between the two publishers (the app's own counters,
 * the serial link's counters of the PIL bridge) comes in through telemetry_counts_t.
 */
#ifndef FSW_APP_TELEMETRY_PACK_H
#define FSW_APP_TELEMETRY_PACK_H

#include <stdint.h>

#include "boundary.h"
#include "fsw/fsw.h"
#include "lander_housekeeping_t.h"
#include "lander_image_request_t.h"

/** Counters of the publishing process, added to the message boundary's. */
typedef struct {
    uint32_t app_faults;         /**< app fault bits raised this step */
    uint32_t app_faults_latched; /**< ... and since the start */
    uint32_t safe_commands;      /**< substitute commands sent */
    uint32_t link_gaps;          /**< PIL: link timeouts + target-side gaps (0 for the app) */
    uint32_t link_repeats;       /**< PIL: stale replies + target-side repeats */
    uint32_t link_out_of_order;  /**< PIL: target-side old frames */
    uint32_t link_corrupt;       /**< PIL: CRC errors and malformed frames, both ends */
} telemetry_counts_t;

/**
 * FSW_HK of one step: the step's header (utime, seq, step), the output `o`, the phase's elapsed time,
 * the boundary's message counters plus `c`'s, and the navigation block (`o->nav`).
 */
void telemetry_pack_hk(int64_t utime, int64_t seq, int64_t step, double phase_time_s, const fsw_output_t *o,
                       const boundary_t *bnd, const telemetry_counts_t *c, lander_housekeeping_t *h);

/** FSW_IMAGE_REQUEST of the output's current request. */
void telemetry_pack_image_request(int64_t utime, int64_t seq, const fsw_output_t *o, lander_image_request_t *r);

#endif /* FSW_APP_TELEMETRY_PACK_H */
