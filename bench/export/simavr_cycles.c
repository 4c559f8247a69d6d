/* scripts/export_bench's cycle counter: runs an ATmega328P firmware (avr_main.c) in simavr
 * at 16 MHz and prints, from the simulated cycle counter at the firmware's GPIOR0 marks,
 *   step_max step_mean latch_tick_max latch_only calibration
 * in cycles: cdc_step on ticks that do not latch (max, mean), on ticks that do (max), and
 * one cdc_latch alone, and the firmware's calibration loop (4000 cycles by the instruction
 * set's timings, plus the few of the loop's set-up). Usage: simavr_cycles FIRMWARE.elf TICKS_PER_LATCH */
#include <stdio.h>
#include <stdlib.h>

#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_io.h>

#define GPIOR0_DATA_ADDRESS 0x3E /* I/O 0x1E + 0x20 */

static avr_cycle_count_t start, latch_start, calibration_start, calibration;
static long tick, ticks_per_latch;
static double step_sum;
static long step_count;
static avr_cycle_count_t step_max, latch_tick_max, latch_only;

static void on_mark(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param) {
  (void)addr;
  (void)param;
  if (v == 1) start = avr->cycle;
  if (v == 2) {
    const avr_cycle_count_t c = avr->cycle - start;
    if (tick % ticks_per_latch == 0) {
      if (c > latch_tick_max) latch_tick_max = c;
    } else {
      if (c > step_max) step_max = c;
      step_sum += (double)c;
      ++step_count;
    }
    ++tick;
  }
  if (v == 3) latch_start = avr->cycle;
  if (v == 4) latch_only = avr->cycle - latch_start;
  if (v == 5) calibration_start = avr->cycle;
  if (v == 6) calibration = avr->cycle - calibration_start;
}

int main(int argc, char **argv) {
  static elf_firmware_t f; /* zero-initialised */
  avr_t *avr;
  int state;
  if (argc != 3) {
    fprintf(stderr, "usage: simavr_cycles FIRMWARE.elf TICKS_PER_LATCH\n");
    return 2;
  }
  ticks_per_latch = atol(argv[2]);
  if (elf_read_firmware(argv[1], &f) != 0) {
    fprintf(stderr, "simavr_cycles: cannot read %s\n", argv[1]);
    return 2;
  }
  avr = avr_make_mcu_by_name("atmega328p");
  if (!avr) return 2;
  avr_init(avr);
  avr->frequency = 16000000;
  avr_load_firmware(avr, &f);
  avr_register_io_write(avr, GPIOR0_DATA_ADDRESS, on_mark, NULL);
  do state = avr_run(avr);
  while (state != cpu_Done && state != cpu_Crashed);
  if (state == cpu_Crashed || step_count == 0 || latch_only == 0) {
    fprintf(stderr, "simavr_cycles: the firmware did not run to its end\n");
    return 1;
  }
  printf("%lu %.0f %lu %lu %lu\n", (unsigned long)step_max, step_sum / (double)step_count,
         (unsigned long)latch_tick_max, (unsigned long)latch_only, (unsigned long)calibration);
  return 0;
}
