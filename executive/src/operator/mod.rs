//! The operator interface: the executive serves orders over iceoryx2 request–response
//! (`clutch serve`), and the operator's commands (`clutch look | pick | clear | status |
//! abort`) are its clients; monitors follow the progress events.

pub mod client;
pub mod messages;
pub mod server;
pub mod view;
