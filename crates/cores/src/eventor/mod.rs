pub mod pe_array;
pub mod pe_zi;
