ekf_n20_kzkt_pe.v
ekf_n20_kzkt.v
