//! all-MiniLM-L6-v2: candle's weights and tokenizer (`embed`) under a forward pass of our
//! own (`bert_forward`) whose linear layers stream the weights once per pass (`panel_linear`),
//! read only from the files pinned by SHA-256 (`pinned`).

pub mod bert_forward;
pub mod embed;
pub mod panel_linear;
pub mod pinned;
