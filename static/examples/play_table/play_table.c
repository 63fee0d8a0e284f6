/*
 * play_table.c - plays a gait-designer joint table on a desktop computer.
 *
 * It shows the loop a microcontroller runs: at every frame period, send each
 * column of the current frame to the servo with that column's ID.  Here the
 * "servo bus" is standard output.  Write the table with
 *
 *   gait-designer export --robot mk3 --planner sway --format c-header --out gait_table.h
 *
 * then build and run (the header is found next to this file or with -I):
 *
 *   cc -std=c99 -Wall -Wextra -pedantic -I. play_table.c -o play_table
 *   ./play_table           prints the table's size and timing
 *   ./play_table --dump    prints every frame as time_ms,id<ID>... (the servo-csv export)
 *   ./play_table --bus     prints the servo commands frame by frame
 */
#include <stdio.h>
#include <string.h>

#include "gait_table.h"

static const char *type_name(uint8_t type)
{
    switch (type) {
    case GAIT_TYPE_PWM: return "pwm";
    case GAIT_TYPE_DYNAMIXEL_AX: return "dynamixel-ax";
    case GAIT_TYPE_DYNAMIXEL_X: return "dynamixel-x";
    case GAIT_TYPE_KONDO_ICS: return "kondo-ics";
    case GAIT_TYPE_FEETECH_STS: return "feetech-sts";
    default: return "unknown";
    }
}

/* On a robot this writes one servo: a pulse width for pwm, a Goal Position for
 * Dynamixel (protocol 1.0 address 30 on AX, 2.0 address 116 on X), a position
 * command for Kondo ICS and Feetech STS. */
static void write_servo(unsigned long time_us, unsigned column, long value)
{
    printf("t=%lu.%03lu ms id=%u %s %ld\n", time_us / 1000UL, time_us % 1000UL,
           (unsigned)gait_servo_ids[column], type_name(gait_servo_types[column]), value);
}

int main(int argc, char **argv)
{
    unsigned long frame;
    unsigned column;
    int dump = argc > 1 && strcmp(argv[1], "--dump") == 0;
    int bus = argc > 1 && strcmp(argv[1], "--bus") == 0;

    if (!dump && !bus) {
        printf("frames: %lu\n", (unsigned long)GAIT_FRAME_COUNT);
        printf("servos: %u\n", (unsigned)GAIT_SERVO_COUNT);
        printf("frame period: %lu us\n", (unsigned long)GAIT_FRAME_PERIOD_US);
        printf("duration: %.3f s\n", (double)(GAIT_FRAME_COUNT - 1) * (double)GAIT_FRAME_PERIOD_US / 1e6);
        return 0;
    }
    if (dump) {
        printf("time_ms");
        for (column = 0; column < GAIT_SERVO_COUNT; ++column)
            printf(",id%u", (unsigned)gait_servo_ids[column]);
        printf("\n");
    }
    for (frame = 0; frame < GAIT_FRAME_COUNT; ++frame) {
        unsigned long time_us = frame * GAIT_FRAME_PERIOD_US;   /* when this frame is due */
        if (dump)
            printf("%.3f", (double)time_us / 1000.0);
        for (column = 0; column < GAIT_SERVO_COUNT; ++column) {
            long value = (long)GAIT_FRAME_VALUE(frame, column);
            if (dump)
                printf(",%ld", value);
            else
                write_servo(time_us, column, value);
        }
        if (dump)
            printf("\n");
    }
    return 0;
}
