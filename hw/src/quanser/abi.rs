//! Constants of Quanser's HIL C API (`hil.h`) and of the Q8-USB, shared by the
//! `quanser` backend and the simulated HIL library (`fjr-sim-hil`).

/// `t_clock` `HARDWARE_CLOCK_0`: the board's first hardware timer (`hil.h`).
pub const HARDWARE_CLOCK_0: i32 = 0;
/// `hil_task_start`'s `num_samples` (a `t_uint32`) for "until stopped": Quanser's
/// examples pass `-1` (`position_control_example.c`: `samples = -1; /* read
/// continuously */`), i.e. all bits set.
pub const INFINITE_SAMPLES: u32 = u32::MAX;

/// `t_digital_state` `DIGITAL_STATE_LOW` (`hil.h`).
pub const DIGITAL_STATE_LOW: i32 = 0;
/// `t_digital_state` `DIGITAL_STATE_HIGH`.
pub const DIGITAL_STATE_HIGH: i32 = 1;
/// `t_digital_state` `DIGITAL_STATE_TRISTATE`: the only expiration state a Q8-series
/// digital output supports (`hil.h`, `hil_watchdog_set_digital_expiration_state`).
pub const DIGITAL_STATE_TRISTATE: i32 = 2;
/// `t_digital_state` `DIGITAL_STATE_NO_CHANGE`.
pub const DIGITAL_STATE_NO_CHANGE: i32 = 3;

/// Encoder inputs of a Q8-USB.
pub const Q8_USB_ENCODERS: u32 = 8;
/// Analog outputs of a Q8-USB (±10 V).
pub const Q8_USB_ANALOG_OUTPUTS: u32 = 8;
/// Digital inputs of a Q8-USB.
pub const Q8_USB_DIGITAL_INPUTS: u32 = 8;
/// Digital outputs of a Q8-USB.
pub const Q8_USB_DIGITAL_OUTPUTS: u32 = 8;
/// The Q8-USB's analog output range, volts.
pub const Q8_USB_ANALOG_RANGE: (f64, f64) = (-10.0, 10.0);
/// The fastest sampling rate of a Q8-USB in its default `update_rate=normal` mode;
/// above it the board needs the card-specific option `update_rate=fast`.
pub const Q8_USB_NORMAL_MAX_HZ: f64 = 1000.0;
/// The Q8-USB's card-specific option for the normal update rate (QUARC's default, as
/// its generated HIL Initialize code passes: `"update_rate=normal;decimation=1"`).
pub const UPDATE_RATE_NORMAL: &str = "update_rate=normal";
/// The Q8-USB's card-specific option for sampling above 1 kHz.
pub const UPDATE_RATE_FAST: &str = "update_rate=fast";
