//! The reports of a graded class: JUnit XML for CI (`junit`), Gradescope's
//! autograder results for one submission (`gradescope`) and a static HTML
//! folder for people (`html`). The JSON document is the [`ClassReport`] itself,
//! serialised (`super::ClassReport`).
//!
//! In: a [`super::ClassReport`] with its pictures. Out: files, written through
//! `crate::output` (whole or not at all). Refuses: a report folder that exists
//! and was not written by `grade` (it holds no marker file).

pub mod gradescope;
pub mod histogram;
pub mod html;
pub mod junit;

pub use gradescope::gradescope_json;
pub use html::{write_html, MARKER};
pub use junit::junit_xml;
