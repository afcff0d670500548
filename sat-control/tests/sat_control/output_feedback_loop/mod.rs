//! The output-feedback loop's own behaviour: its one known acceleration and its statuses
//! (`kappa_and_status`), and its self-reset after refused measurements (`self_reset`). Its
//! closed-loop bounds on a plant are in `closed_loop`.

mod kappa_and_status;
mod self_reset;
