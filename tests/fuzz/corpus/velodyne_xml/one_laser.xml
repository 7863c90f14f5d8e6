<?xml version="1.0" encoding="UTF-8" standalone="yes" ?>
<!DOCTYPE boost_serialization>
<boost_serialization signature="serialization::archive" version="4">
<DB class_id="0" tracking_level="1" version="0" object_id="_0">
	<distLSB_>0.2</distLSB_>
	<points_ class_id="7" tracking_level="0" version="0">
		<count>64</count>
		<item_version>1</item_version>
		<item class_id="8" tracking_level="0" version="1">
			<px class_id="9" tracking_level="1" version="1" object_id="_1">
				<id_>0</id_>
				<rotCorrection_>0</rotCorrection_>
				<vertCorrection_>-15</vertCorrection_>
				<distCorrection_>0</distCorrection_>
				<distCorrectionX_>0</distCorrectionX_>
				<distCorrectionY_>0</distCorrectionY_>
				<vertOffsetCorrection_>0</vertOffsetCorrection_>
				<horizOffsetCorrection_>0</horizOffsetCorrection_>
				<focalDistance_>0</focalDistance_>
				<focalSlope_>0</focalSlope_>
			</px>
		</item>
	</points_>
</DB>
</boost_serialization>
