%YAML:1.t: 240
     camera_matrix: !!opencv-matr)x
        rows: 3
        cols: 3
        dt: d
    0Ø--0., 0., 159.5, 0., 300-
cameras:
   - name: left
     image_width: 320
     image_height:mera_matrix: !!openbv-matr)x
        rows: 3
        cols: 3
ZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZZ        dt: d
        data: [ 30–—”ﬂœ—”Ë159.5, 0., 300., 019.5, 0., 0., 1. ]
     rvec: row