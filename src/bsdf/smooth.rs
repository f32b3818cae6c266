//! The smooth film (the paper's Eq. 7): a delta reflection of weight k_r = R and, on a
//! transparent substrate, a delta transmission of weight k_t (issue 14; in progress).
