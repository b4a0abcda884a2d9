// pantilt firmware: two hobby servos on Timer1's hardware PWM (D9 pan = OC1A, D10 tilt =
// OC1B), commanded over serial at 115200 baud in the line protocol of docs/protocol.md
// (protocol.cpp, plain C++ shared with the host tests). ATmega328P at 16 MHz (Uno, Nano).
//
// Timer1: fast PWM mode 14, TOP = ICR1 = 39999, prescaler 8: 0.5 us ticks, 20 ms frames.
// The pulse is made by the hardware, so no interrupt can add jitter to it; OCR1A/OCR1B are
// double-buffered in this mode, so a new width takes effect from the next frame. A pulse of
// w half-microseconds is OCR = w - 1 (the output is high for OCR + 1 ticks).
#include <Arduino.h>
#include <avr/eeprom.h>
#include <avr/interrupt.h>
#include <avr/wdt.h>

#include "protocol.h"

// File-local with `static`, not an unnamed namespace: the Arduino IDE writes prototypes for
// the .ino's functions at global scope.
static pantilt_fw::State state;
static pantilt_fw::LineAssembler assembler;
static volatile uint8_t frames_elapsed = 0;  // counted by the overflow interrupt, consumed by loop()
static char reply[pantilt_fw::kReplyMax];

static void send_line(const char* line) {
  Serial.print(line);
  Serial.print('\n');
}

/// 16-bit timer registers are written through a shared temporary byte: with interrupts off.
static void write_widths() {
  const uint8_t sreg = SREG;
  cli();
  OCR1A = state.current_half_us[pantilt_fw::kPan] - 1;
  OCR1B = state.current_half_us[pantilt_fw::kTilt] - 1;
  SREG = sreg;
}

/// Timer1's count, read with interrupts off (16-bit registers share a temporary byte).
static uint16_t timer1_count() {
  const uint8_t sreg = SREG;
  cli();
  const uint16_t count = TCNT1;
  SREG = sreg;
  return count;
}

/// Connects or disconnects the outputs only between pulses: a pulse starts at the frame's
/// BOTTOM and ends at its compare match (2.5 ms at most), so switching mid-pulse would make a
/// runt pulse, shorter than the limits. Waits at most the 2.5 ms of a pulse.
static void set_attached(bool attached) {
  for (;;) {
    const uint16_t count = timer1_count();
    if (count > pantilt_fw::kHardMaxHalfUs + 16 && count < 39900) break;
  }
  if (attached) {
    TCCR1A |= _BV(COM1A1) | _BV(COM1B1);
  } else {
    TCCR1A &= uint8_t(~(_BV(COM1A1) | _BV(COM1B1)));  // the pins fall back to PORTB: low
  }
}

static void load_settings() {
  uint8_t bytes[pantilt_fw::kSettingsBytes];
  eeprom_read_block(bytes, nullptr, sizeof bytes);
  pantilt_fw::Settings settings = pantilt_fw::default_settings();
  if (!pantilt_fw::decode_settings(bytes, settings)) {
    // Blank or corrupt EEPROM, or an older layout: the defaults, written back.
    pantilt_fw::encode_settings(settings, bytes);
    eeprom_update_block(bytes, nullptr, sizeof bytes);
  }
  pantilt_fw::init_state(state, settings);
}

static void save_settings() {
  uint8_t bytes[pantilt_fw::kSettingsBytes];
  pantilt_fw::encode_settings(state.settings, bytes);
  eeprom_update_block(bytes, nullptr, sizeof bytes);
  state.settings_changed = false;
}

// After a watchdog reset the watchdog stays on with its shortest timeout: switch it off
// before the C runtime and Arduino's init() run (avr-libc's .init3 idiom).
extern "C" void disable_watchdog_at_reset() __attribute__((naked, used, section(".init3")));
extern "C" void disable_watchdog_at_reset() {
  MCUSR = 0;
  wdt_disable();
}

ISR(TIMER1_OVF_vect) { ++frames_elapsed; }

void setup() {
  load_settings();
  // Timer1 as described above. Arduino's init() left it in 8-bit phase-correct PWM (WGM10
  // set): start from zero. The parked widths are in OCR1A/B before the pins become outputs.
  TCCR1B = 0;
  TCCR1A = 0;
  ICR1 = 39999;
  write_widths();
  TCCR1A = _BV(WGM11);
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS11);
  set_attached(true);
  DDRB |= _BV(DDB1) | _BV(DDB2);
  TIMSK1 = _BV(TOIE1);
  Serial.begin(115200);
  pantilt_fw::banner(reply, sizeof reply);
  send_line(reply);
  wdt_enable(WDTO_250MS);
}

void loop() {
  // At most one line a pass, so that the frames and the watchdog are served however fast the
  // host writes (a flood of lines must never reset the board).
  if (Serial.available() >= SERIAL_RX_BUFFER_SIZE - 1) {
    // The receive buffer is full: characters arriving now are lost (it keeps the oldest).
    // Drop what it holds and the line under way; the next line end is answered error:8.
    assembler.mark_gap();
    while (Serial.available() > 0) Serial.read();
  }
  for (uint8_t n = 0; n <= pantilt_fw::kLineMax + 2 && Serial.available() > 0; ++n) {
    const pantilt_fw::LineAssembler::Event event = assembler.feed(char(Serial.read()));
    if (event == pantilt_fw::LineAssembler::kLine) {
      const bool was_attached = state.attached;
      pantilt_fw::handle_line(state, assembler.line(), reply, sizeof reply);
      send_line(reply);
      if (state.attached != was_attached) set_attached(state.attached);
      break;
    }
    if (event != pantilt_fw::LineAssembler::kNone) {
      pantilt_fw::refusal_reply(event, reply, sizeof reply);
      send_line(reply);
      break;
    }
  }
  uint8_t frames;
  {
    const uint8_t sreg = SREG;
    cli();
    frames = frames_elapsed;
    frames_elapsed = 0;
    SREG = sreg;
  }
  if (frames > 0) {
    // The slew limit per elapsed frame; the widths for the next frame.
    while (frames-- > 0) pantilt_fw::step_frame(state);
    write_widths();
  }
  if (state.settings_changed) save_settings();
  if (state.hang_requested) {
    Serial.flush();
    for (;;) {
    }
  }
  wdt_reset();
}
