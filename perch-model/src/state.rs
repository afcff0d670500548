//! The mechanism's states and the commands that move it between them.

/// The mechanism's state.
///
/// ```text
/// Tensioning ──reel done──▶ Armed ──trigger()──▶ Triggered ──latency──▶ Closing
/// Closing ──s reaches d₀/d, perch in reach──▶ Gripped      Closing ──s reaches 1──▶ FreeClosed
/// Gripped ──load > capacity──▶ Slipped      Gripped ──escape()──▶ Opening ──reel done──▶ Released
/// Released ──arm()──▶ Armed      FreeClosed, Slipped ──tension()──▶ Tensioning
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum State {
    /// The reel winds the rope and forces the strips open (closure fraction 1 → 0 over the reel
    /// time); becomes `Armed` when done.
    Tensioning,
    /// Latched open by the caliper, ready to trigger (closure fraction 0).
    Armed,
    /// Trigger commanded; the servo is releasing the caliper (trigger latency).
    Triggered,
    /// The strips are snapping closed (second-order closure fraction).
    Closing,
    /// The strips hold the perch; the pinch builds over the pinch time after contact.
    Gripped,
    /// The strips closed on nothing (no perch within reach, or a perch at most d₀ thick).
    FreeClosed,
    /// The load exceeded the grip capacity; the drone came off and the strips snapped shut.
    Slipped,
    /// Escape: the reel re-tensions the strips, the capacity ramps down to zero over the reel time.
    Opening,
    /// Open again after an escape, off the perch; `arm()` latches it (`Armed`).
    Released,
}

impl State {
    /// Every state.
    pub const ALL: [State; 9] = [
        State::Tensioning,
        State::Armed,
        State::Triggered,
        State::Closing,
        State::Gripped,
        State::FreeClosed,
        State::Slipped,
        State::Opening,
        State::Released,
    ];
}

/// A command to the mechanism.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum MechanismCommand {
    /// Release the caliper (servo): legal in `Armed`.
    Trigger,
    /// Open the strips to leave the perch: legal in `Gripped`.
    Escape,
    /// Wind the reel to open closed strips: legal in `FreeClosed` and `Slipped`.
    Tension,
    /// Latch the opened strips: legal in `Released`.
    Arm,
}

impl MechanismCommand {
    /// Every command.
    pub const ALL: [MechanismCommand; 4] = [
        MechanismCommand::Trigger,
        MechanismCommand::Escape,
        MechanismCommand::Tension,
        MechanismCommand::Arm,
    ];

    /// Whether the command is legal in `state`.
    pub fn is_legal_in(self, state: State) -> bool {
        matches!(
            (self, state),
            (MechanismCommand::Trigger, State::Armed)
                | (MechanismCommand::Escape, State::Gripped)
                | (
                    MechanismCommand::Tension,
                    State::FreeClosed | State::Slipped
                )
                | (MechanismCommand::Arm, State::Released)
        )
    }
}
