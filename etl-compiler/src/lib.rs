//! ETL compiler.
