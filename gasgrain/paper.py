"""Reference values from the paper (Hilton & Cleary), for side-by-side reporting."""

#: Table 2: d [m] -> (bed packing fraction eps, bulk packing fraction eps_b, N)
TABLE2 = {0.002: (0.626, 0.611, 291914), 0.003: (0.624, 0.604, 85585),
          0.004: (0.623, 0.597, 35640), 0.005: (0.620, 0.591, 18079),
          0.006: (0.619, 0.587, 10374)}
#: Table 3: d_f [m] (d_c = 6 mm) -> (N^f, T / T^CGM)
TABLE3 = {0.002: (280098, 68.64), 0.003: (82992, 15.73), 0.004: (35012, 4.22)}
