<?xml version="1.0"?>
<opencv_storage>
<image_width>64</image_width>
<image_height>48</image_height>
<camera_matrix type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt>
<data>50. 0. 31.5 0. 50. 23.5 0. 0. 1.</data></camera_matrix>
</opencv_storage>
