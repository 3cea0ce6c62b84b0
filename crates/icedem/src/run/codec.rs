//! The encoding of a checkpoint's parts (postcard): each sink's and the driver's state.

use super::RunError;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Encodes one part of a checkpoint (a sink's state).
pub(crate) fn encode_part<T: Serialize>(value: &T) -> Result<Vec<u8>, RunError> {
    postcard::to_stdvec(value).map_err(|e| RunError::Checkpoint(format!("encoding: {e}")))
}

/// Decodes the part of a checkpoint that belongs to the sink `name`.
pub(crate) fn decode_part<T: DeserializeOwned>(name: &str, bytes: &[u8]) -> Result<T, RunError> {
    postcard::from_bytes(bytes)
        .map_err(|e| RunError::Checkpoint(format!("the state of {name} does not decode: {e}")))
}
