//! The rough film, the paper's model (Eq. 8): the rough specular k_r (Eqs. 9–10) as a delta
//! lobe and the diffuse BRDF k_d (Eqs. 15–17) as a continuous one (issue 14; in progress).
