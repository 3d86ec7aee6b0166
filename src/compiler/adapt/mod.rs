pub mod lex;
pub mod source_map;
