//! The error every URDF loading and model validation step returns.

/// A problem with a robot description: which file, which element (a link, a joint, the XML, the
/// selection) and what is wrong, so a user can fix the file without reading the code.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {element}: {message}")]
pub struct RobotError {
    /// The URDF file (or the origin given to `from_urdf_str`, or the model's source for a
    /// deserialized model).
    pub file: String,
    /// The element at fault, e.g. ``link `forearm` `` or ``joint `j2` ``.
    pub element: String,
    /// What is wrong with it.
    pub message: String,
}

impl RobotError {
    /// Build an error.
    pub(crate) fn new(
        file: impl Into<String>,
        element: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        RobotError {
            file: file.into(),
            element: element.into(),
            message: message.into(),
        }
    }
}
