//! The files a run writes, and how: whole or not at all (a temporary file
//! beside the output, renamed when complete, for a regular file; a FIFO or
//! a device written in place), never two outputs on one file, and output
//! folders that name the file in their way. The CSV rows, the PNG figures,
//! the summaries and the MCAP logs of every front end are written through
//! it.

pub mod atomic;
pub mod folder;
pub mod landing;
pub mod lock;
pub mod space;

pub use atomic::{AtomicFile, remove_partial_files};
pub use folder::{check_file_output, check_folder_output, create_output_folder};
pub use landing::{check_distinct_outputs, check_outputs, landing_path};
pub use lock::OutputLock;
pub use space::{available_memory, check_space};
