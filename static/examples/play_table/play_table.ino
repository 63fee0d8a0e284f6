/*
 * play_table.ino - plays a gait-designer joint table on an Arduino.
 *
 * 1. Write the table:  gait-designer export --robot mk3 --planner sway --format c-header --out gait_table.h
 * 2. Put gait_table.h beside this sketch (same folder) and upload.
 *
 * Every GAIT_FRAME_PERIOD_US microseconds the sketch sends one frame: each
 * column goes to the servo with that column's ID, in the servo's own units
 * (direction and offset are already applied by the export).  On AVR boards the
 * table lives in flash (PROGMEM) and is read with GAIT_FRAME_VALUE().
 *
 * PWM servos: the ID in robot.toml is the Arduino pin the servo is wired to.
 * Bus servos (Dynamixel, Kondo ICS, Feetech STS): fill in write_servo() with
 * your library's position command, e.g. Dynamixel2Arduino's
 * dxl.setGoalPosition(id, value) - the values are already raw positions.
 */
#include <Servo.h>

#include "gait_table.h"

static Servo pwm_servo[GAIT_SERVO_COUNT];
static uint16_t frame = 0;
static unsigned long start_us = 0;

static void write_servo(uint8_t column, long value)
{
    switch (gait_servo_types[column]) {
    case GAIT_TYPE_PWM:
        pwm_servo[column].writeMicroseconds((int)value);   /* pulse width [us] */
        break;
    case GAIT_TYPE_DYNAMIXEL_AX:   /* Goal Position, address 30, 0..1023 */
    case GAIT_TYPE_DYNAMIXEL_X:    /* Goal Position, address 116, 0..4095 */
    case GAIT_TYPE_KONDO_ICS:      /* ICS position, 3500..11500 */
    case GAIT_TYPE_FEETECH_STS:    /* goal position, 0..4095 */
    default:
        /* bus_set_position(gait_servo_ids[column], value); */
        break;
    }
}

static void send_frame(uint16_t f)
{
    for (uint8_t column = 0; column < GAIT_SERVO_COUNT; ++column)
        write_servo(column, (long)GAIT_FRAME_VALUE(f, column));
}

void setup()
{
    for (uint8_t column = 0; column < GAIT_SERVO_COUNT; ++column)
        if (gait_servo_types[column] == GAIT_TYPE_PWM)
            pwm_servo[column].attach(gait_servo_ids[column]);
    send_frame(0);       /* the standing pose the walk starts from */
    delay(2000);         /* let the robot settle before walking */
    start_us = micros();
}

void loop()
{
    if (frame >= GAIT_FRAME_COUNT)
        return;          /* walk done: hold the last pose (reset to walk again) */
    if (micros() - start_us >= (unsigned long)frame * GAIT_FRAME_PERIOD_US) {
        send_frame(frame);
        ++frame;
    }
}
