/* Firmware for scripts/export_bench: calls an exported controller on an ATmega328P and marks
 * the start and end of every call by writing GPIOR0, which simavr_cycles.c watches (it
 * records the simulated cycle counter at each write). Not part of the controller. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <util/delay_basic.h>

#include "cdc_controller.h"

#define MARK(v) (GPIOR0 = (v))

cdc_state st;
cdc_real q[CDC_N], qd[CDC_N], tau[CDC_N];

int main(void) {
  long k;
  int i;
  /* A measurement near a trajectory: errors of a few mrad and mrad/s, so that s and the
   * saturation are in their working range (the soft-float routines' times vary a little
   * with the operands). */
  for (i = 0; i < CDC_N; ++i) {
    q[i] = (cdc_real)(0.3 + 0.002 * i);
    qd[i] = (cdc_real)(0.01 - 0.003 * i);
  }
  cdc_init(&st);
  /* Ticks 0 .. 2 CDC_TICKS_PER_LATCH: three of them latch, the others only step. */
  for (k = 0; k <= 2 * CDC_TICKS_PER_LATCH; ++k) {
    MARK(1);
    cdc_step(&st, q, qd, tau);
    MARK(2);
    q[0] += (cdc_real)0.0001;
  }
  /* One latch alone (a row in the middle of the table). */
  MARK(3);
  cdc_latch(&st, CDC_SAMPLES / 2);
  MARK(4);
  /* Calibration: _delay_loop_2(1000) takes 4 cycles per iteration, 4000 in all. */
  MARK(5);
  _delay_loop_2(1000);
  MARK(6);
  cli();
  sleep_enable();
  sleep_cpu(); /* interrupts off: simavr stops here */
  return 0;
}
