//! Codes on the wire: an enum that travels as a `u32` and is read back through `from_code`,
//! which refuses unknown values (the bytes come from another process; an unknown
//! discriminant cast to an enum would be undefined behaviour).

/// A code on the wire that is none of its kind's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("unknown {kind} code {code}")]
pub struct UnknownCode {
    pub kind: &'static str,
    pub code: u32,
}

/// An enum that travels as a `u32` code: `code`, `from_code` (which refuses unknown codes),
/// `name`, `Display`, and `ALL` and `KIND` (for the layout table other languages are checked
/// against). The service's codes (`twinstar-api`) and the process group's (`shared::messages`)
/// are made by it.
#[macro_export]
macro_rules! code_enum {
    ($(#[$meta:meta])* pub enum $name:ident as $kind:literal {
        $($(#[$vmeta:meta])* $variant:ident = $code:literal, $text:literal;)+
    }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name {
            $($(#[$vmeta])* $variant,)+
        }

        impl $name {
            pub const ALL: &[$name] = &[$($name::$variant,)+];
            pub const KIND: &str = $kind;

            pub const fn code(self) -> u32 {
                match self {
                    $(Self::$variant => $code,)+
                }
            }

            pub fn from_code(code: u32) -> Result<Self, $crate::UnknownCode> {
                match code {
                    $($code => Ok(Self::$variant),)+
                    _ => Err($crate::UnknownCode { kind: $kind, code }),
                }
            }

            pub const fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $text,)+
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}
