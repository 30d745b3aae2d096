//! The run's markdown documents.

/// The summary document: `summary` as it is if it is markdown already (a
/// heading first), else as a text block under a heading.
pub(super) fn summary_markdown(name: &str, summary: &str) -> String {
    if summary.trim_start().starts_with('#') {
        summary.to_owned()
    } else {
        format!(
            "# Summary: {name}\n\n```text\n{}\n```\n",
            summary.trim_end()
        )
    }
}

/// The scenario document: the scenario file as a TOML block.
pub(super) fn scenario_markdown(name: &str, text: &str) -> String {
    format!("# Scenario: {name}\n\n```toml\n{}\n```\n", text.trim_end())
}
